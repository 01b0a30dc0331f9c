"""The observation, built from joint state and an object estimate - in training and on robots.

The hand's pose is forward kinematics of the joint positions and its velocity ``J(q) qdot``,
the whole vector in one compiled call (:func:`observation_into`), so the same code serves the
simulator (joint state from PyBullet), the CAN target (joint state from the motors) and the
exported-policy runtime. Layout: :mod:`anthro_stack.envs.layout`. Euler angles
follow PyBullet's roll-pitch-yaw convention (R = Rz(yaw) Ry(pitch) Rx(roll)).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from anthro_stack.control.chain import Chain, forward_kinematics, rotation_rpy
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.envs.layout import COMMAND_STATE, observation_size
from anthro_stack.types import JointCommand


class ObjectState(NamedTuple):
    """The object's state in the world frame, each a C-contiguous float64 array of 3 (a named
    tuple: :func:`observation_into` takes it whole and reads its fields by name).

    Attributes:
        position: [m].
        rpy: roll, pitch, yaw [rad].
        linear: linear velocity [m/s].
        angular: angular velocity [rad/s].
    """

    position: np.ndarray
    rpy: np.ndarray
    linear: np.ndarray
    angular: np.ndarray


@njit(cache=True)
def observation_into(  # pragma: no cover - compiled
    chain: Chain,
    q: np.ndarray,
    qd: np.ndarray,
    obj: ObjectState,
    with_hand: bool,
    out: np.ndarray,
) -> None:
    """The observation's fields before the command state (:mod:`anthro_stack.envs.layout`)
    into ``out``: the hand's pose by forward kinematics of the arm joints of ``q`` on
    ``chain``, its twist
    ``J(q) qd`` (``numpy.dot``: numpy's ``J @ qd``, the same BLAS call), the object's state
    ``obj`` and, ``with_hand``, the hand opening ``q[-1]``, in the order of the layout's fields
    (``tests/envs/test_observation.py`` checks them by its slices). Units as
    :meth:`ObservationBuilder.build`'s."""
    n = chain.axis.shape[0]
    R = np.empty((3, 3))
    p = np.empty(3)
    J = np.empty((6, n))
    forward_kinematics(chain, q[:n], R, p, J, True)
    twist = np.dot(J, np.ascontiguousarray(qd[:n]))
    rpy = np.empty(3)
    rotation_rpy(R, rpy)
    for k in range(3):
        out[k] = p[k]
        out[3 + k] = rpy[k]
        out[6 + k] = twist[k]
        out[9 + k] = twist[3 + k]
        out[12 + k] = obj.position[k]
        out[15 + k] = obj.rpy[k]
        out[18 + k] = obj.position[k] - p[k]
        out[21 + k] = obj.linear[k]
        out[24 + k] = obj.angular[k]
    if with_hand:
        out[27] = q[n]


def _writable(x: np.ndarray) -> np.ndarray:
    """``x`` as a writable, C-contiguous float64 array (itself where it is one)."""
    return np.require(x, np.float64, ("C", "W"))


class ObservationBuilder:
    """``build(q, qd, object state) -> observation`` for one task.

    Args:
        task: ``"push"`` or ``"pick_and_place"`` (adds the gripper's opening).
        kin: the robot's kinematics.
    """

    def __init__(self, task: str, kin: ArmKinematics, command_state: bool = False) -> None:
        joints = len(kin.robot.commanded)
        if command_state and joints != COMMAND_STATE[0].size:
            raise ValueError(
                f"command_state observations hold {COMMAND_STATE[0].size} joints; robot "
                f"{kin.robot.name!r} commands {joints}"
            )
        self.kin = kin
        self.task = task
        self.with_hand = task == "pick_and_place"
        self.command_state = command_state
        #: the observation's size, and where the command state starts in it
        self.size = observation_size(task, command_state)
        self._command_start = observation_size(task)
        # the call compiled (or loaded from numba's cache) now, not in the first action of a
        # host loop (deploy over CAN builds every observation here: 11 ms late there, once);
        # build passes the same types
        z, n = np.zeros, len(kin.robot.commanded)
        observation_into(
            self.kin.chain, z(n), z(n), ObjectState(z(3), z(3), z(3), z(3)), self.with_hand,
            np.empty(self.size),
        )  # fmt: skip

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
            q, qd: the commanded joints' positions [rad, m] and velocities [rad/s, m/s].
            obj_pos [m], obj_rpy [rad], obj_lin [m/s], obj_ang [rad/s]: the cube's state.
            command: the last command the guard wrote (needed with ``command_state``).
        """
        out = np.empty(self.size)
        w = _writable  # (the call's one compiled type; a copy only where an array is not it)
        obj = ObjectState(w(obj_pos), w(obj_rpy), w(obj_lin), w(obj_ang))
        observation_into(self.kin.chain, w(q), w(qd), obj, self.with_hand, out)
        if self.command_state:
            if command is None:
                raise ValueError("command_state observations need the last written command")
            out[self._command_start :] = np.concatenate(
                [command.position - q, command.velocity - qd, command.acceleration]
            )
        return out
