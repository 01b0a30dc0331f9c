"""Inverse dynamics of the URDF model (Pinocchio's RNEA): the feed-forward torque a host sends
with each MIT command, so that the motors' PD terms only correct errors instead of holding the
arm up against gravity.

Units: rad, rad/s, rad/s^2 -> N m (the hand: m, m/s, m/s^2 -> N). Joint order:
``anthro_stack.robot.JOINTS``. The model is the URDF as written: on a real arm (or a randomized
simulation) its masses are wrong by what the CAD is wrong, which the PD terms absorb.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from anthro_stack.robot import JOINTS, urdf_path


class InverseDynamics:
    """``torque(q, v, a)`` of the URDF model; ``gravity(q)`` is its v = a = 0 case."""

    def __init__(self) -> None:
        self.model = pin.buildModelFromUrdf(str(urdf_path()))
        names = tuple(self.model.names[i] for i in range(1, self.model.njoints))
        if names != JOINTS:
            raise RuntimeError(f"URDF joints {names} differ from {JOINTS}")
        self.data = self.model.createData()

    def torque(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        return np.array(pin.rnea(self.model, self.data, q, v, a))

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, q))
