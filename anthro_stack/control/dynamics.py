"""Inverse dynamics of a robot's URDF model (Pinocchio's RNEA): the feed-forward torque a host
sends with each MIT command, so that the motors' PD terms only correct errors instead of holding
the arm up against gravity.

Units: rad, rad/s, rad/s^2 -> N m (a prismatic gripper joint: m, m/s, m/s^2 -> N). Joint order:
the robot's commanded joints (``RobotSpec.commanded``); a mimic finger moves with its leader,
and its force adds to the leader's (one motor drives both). The model is the URDF as written: on
a real arm (or a randomized simulation) its masses are wrong by what the CAD is wrong, which the
PD terms absorb.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from anthro_stack.robot import RobotSpec, commanded_index


class InverseDynamics:
    """``torque(q, v, a)`` of ``robot``'s URDF model; ``gravity(q)`` is its v = a = 0 case."""

    def __init__(self, robot: RobotSpec) -> None:
        self.model = pin.buildModelFromUrdf(str(robot.urdf_path))
        names = tuple(self.model.names[i] for i in range(1, self.model.njoints))
        if self.model.nq != len(names):
            raise RuntimeError(f"{robot.urdf_path}: a joint with more than one coordinate")
        # the full configuration from the commanded one: each model joint's source index
        self._source = commanded_index(robot, names)
        self.data = self.model.createData()

    def _full(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x, dtype=np.float64)[self._source]

    def _commanded(self, tau: np.ndarray, n: int) -> np.ndarray:
        out = np.zeros(n)
        np.add.at(out, self._source, tau)
        return out

    def torque(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        tau = pin.rnea(self.model, self.data, self._full(q), self._full(v), self._full(a))
        return self._commanded(np.asarray(tau), len(q))

    def gravity(self, q: np.ndarray) -> np.ndarray:
        tau = pin.computeGeneralizedGravity(self.model, self.data, self._full(q))
        return self._commanded(np.asarray(tau), len(q))
