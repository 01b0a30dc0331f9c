"""Any robot of ``controllers/robots/`` alone in a PyBullet world: its forward kinematics and
PyBullet's own IK, the peer the kinematics are checked and benchmarked against
(``anthro-stack bench ik --robot NAME``, ``tests/sim/test_bare.py``).

The URDF is loaded with a fixed base and without merging fixed links, so every URDF link
(the end-effector frame included) is a PyBullet link. Units: m, rad.
"""

from __future__ import annotations

import numpy as np
import pybullet as p
from pybullet_utils import bullet_client

from anthro_stack.robot import RobotSpec


class BareArm:
    """``spec``'s URDF in a DIRECT PyBullet client (module docstring)."""

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self.client = bullet_client.BulletClient(connection_mode=p.DIRECT)
        c = self.client
        self.body = c.loadURDF(str(spec.urdf_path), useFixedBase=True)
        joints = [c.getJointInfo(self.body, i) for i in range(c.getNumJoints(self.body))]
        by_name = {info[1].decode(): info for info in joints}
        links = {info[12].decode(): info[0] for info in joints}
        self.index = [by_name[n][0] for n in spec.arm_joints]
        #: PyBullet's IK returns one value per movable joint, in joint order
        movable = [info[0] for info in joints if info[2] != p.JOINT_FIXED]
        self.ik_slots = [movable.index(i) for i in self.index]
        ee = spec.ee_frame
        self.ee = links[by_name[ee][12].decode()] if ee in by_name else links[ee]

    def set_arm(self, q: np.ndarray) -> None:
        for i, v in zip(self.index, q, strict=True):
            self.client.resetJointState(self.body, i, float(v))

    def frame_pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(position, quaternion xyzw) of the end-effector frame at arm joints ``q``."""
        self.set_arm(q)
        st = self.client.getLinkState(self.body, self.ee, computeForwardKinematics=True)
        return np.array(st[4]), np.array(st[5])

    def ik(
        self, position: np.ndarray, quaternion: np.ndarray, iterations: int | None = None,
        threshold: float | None = None,
    ) -> np.ndarray:  # fmt: skip
        """PyBullet's ``calculateInverseKinematics`` from the current joints (its defaults
        unless given); the arm joints of its answer."""
        kwargs: dict[str, float] = {}
        if iterations is not None:
            kwargs["maxNumIterations"] = iterations
        if threshold is not None:
            kwargs["residualThreshold"] = threshold
        q = self.client.calculateInverseKinematics(
            self.body, self.ee, list(map(float, position)), list(map(float, quaternion)), **kwargs
        )
        return np.array(q)[self.ik_slots]

    def close(self) -> None:
        self.client.disconnect()

    def __enter__(self) -> BareArm:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
