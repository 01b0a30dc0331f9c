"""Every shipped robot's kinematics: Pinocchio's forward kinematics of the robot file's arm
and end-effector frame agree with PyBullet's on the same URDF."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from anthro_stack.control.ik import ArmKinematics
from anthro_stack.robot import load_robot, robot_names
from anthro_stack.sim.bare import BareArm


def test_the_robots_ship():
    assert {"anthro_arm", "panda", "kuka_iiwa", "xarm6"} <= set(robot_names())


@pytest.mark.parametrize("name", robot_names())
def test_pinocchio_and_pybullet_agree_on_the_end_effector(name, rng):
    spec = load_robot(name)
    kin = ArmKinematics(robot=spec)
    with BareArm(spec) as bare:
        for _ in range(50):
            q = kin.lower + (kin.upper - kin.lower) * rng.random(kin.lower.size)
            T = kin.frame_pose(q)
            pos, quat = bare.frame_pose(q)
            np.testing.assert_allclose(pos, T.translation, atol=1e-6)
            R = pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix()
            np.testing.assert_allclose(R, T.rotation, atol=1e-6)
