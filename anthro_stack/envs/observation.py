"""The observation, built from joint state and an object estimate - in training and on robots.

The hand's pose is forward kinematics of the joint positions and its velocity ``J(q) qdot``
(one compiled pass, :meth:`anthro_stack.control.chain.Chain.forward_jacobian`), so the same
code serves the simulator (joint state from PyBullet), the CAN target (joint state from the
motors) and the exported-policy runtime. Layout: :mod:`anthro_stack.envs.layout`. Euler angles
follow PyBullet's roll-pitch-yaw convention (R = Rz(yaw) Ry(pitch) Rx(roll)).
"""

from __future__ import annotations

import numpy as np

from anthro_stack.control.ik import ArmKinematics, rpy_from_rotation
from anthro_stack.types import JointCommand


class ObservationBuilder:
    """``build(q, qd, object state) -> observation`` for one task.

    Args:
        task: ``"push"`` or ``"pick_and_place"`` (adds the hand opening).
        kin: the arm's kinematics (default: a new :class:`ArmKinematics`).
    """

    def __init__(
        self, task: str, kin: ArmKinematics | None = None, command_state: bool = False
    ) -> None:
        self.kin = ArmKinematics() if kin is None else kin
        self.task = task
        self.with_hand = task == "pick_and_place"
        self.command_state = command_state

    def build(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        obj_pos: np.ndarray,
        obj_rpy: np.ndarray,
        obj_lin: np.ndarray,
        obj_ang: np.ndarray,
        command: JointCommand | None = None,
    ) -> np.ndarray:
        """The observation [SI units, world frame].

        Args:
            q, qd: the 8 joint positions [rad, m] and velocities [rad/s, m/s].
            obj_pos [m], obj_rpy [rad], obj_lin [m/s], obj_ang [rad/s]: the cube's state.
            command: the last command the guard wrote (needed with ``command_state``).
        """
        R, p, J = self.kin.chain.forward_jacobian(q[:7])
        twist = J @ qd[:7]
        parts = [
            p,
            rpy_from_rotation(R),
            twist[:3],
            twist[3:],
            obj_pos,
            obj_rpy,
            obj_pos - p,
            obj_lin,
            obj_ang,
        ]
        if self.with_hand:
            parts.append(np.array([q[7]]))
        if self.command_state:
            if command is None:
                raise ValueError("command_state observations need the last written command")
            parts += [command.position - q, command.velocity - qd, command.acceleration]
        return np.concatenate(parts)
