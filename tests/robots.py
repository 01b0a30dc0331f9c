"""The anthro_arm's facts as the tests use them (from its robot file, controllers/robots)."""

from __future__ import annotations

from anthro_stack.control.ik import ArmKinematics
from anthro_stack.robot import load_robot

ROBOT = load_robot()
ARM_JOINTS = ROBOT.arm_joints
HAND_JOINT = ROBOT.gripper.joints[0]
JOINTS = ROBOT.commanded
EE_FRAME = ROBOT.ee_frame
HOME_ARM = ROBOT.home
ROBOTS = ("anthro_arm", "panda", "kuka_iiwa", "xarm6")


def urdf_path():
    return ROBOT.urdf_path


def hand_down_rotation():
    """The anthro_arm's working orientation."""
    return ROBOT.orientation.rotation()


def kinematics() -> ArmKinematics:
    return ArmKinematics(robot=ROBOT)
