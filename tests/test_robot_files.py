"""Robot files (``controllers/robots/*.toml``): every shipped one loads and checks against its
URDF, and a malformed one gets a one-line error naming the key, per rule."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from anthro_stack.paths import data_dir
from anthro_stack.robot import DEFAULT_ROBOT, load_robot, load_robot_file, robot_names
from anthro_stack.tomlio import ConfigError
from tests.robots import ROBOT

PANDA = (data_dir("controllers") / "robots" / "panda.toml").read_text()


def test_every_shipped_robot_loads_and_the_arms_facts_come_from_its_file():
    for name in robot_names():
        spec = load_robot(name)
        assert spec.name == name and len(spec.arm_joints) == len(spec.home) in (6, 7)
    assert ROBOT.name == DEFAULT_ROBOT == "anthro_arm"
    # the anthro hand's working orientation: palm down, fingers forward, tilted 20 deg
    pitch = 0.349066
    R = ROBOT.orientation.rotation()
    np.testing.assert_allclose(R[:, 2], [-np.cos(pitch), 0.0, np.sin(pitch)], atol=1e-12)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('"panda_joint3"', '"panda_joint33"',
         r"arm_joints\[2\]='panda_joint33' is not a revolute or prismatic joint"),
        ('"panda_joint3", "panda_joint4"', '"panda_joint4", "panda_joint3"',
         r"arm_joints\[2\]='panda_joint4' follows 'panda_joint3' in the URDF, not 'panda_joint2'"),
        ('ee_frame = "panda_grasptarget"', 'ee_frame = "tool0"', r"ee_frame='tool0' is not a link"),
        ('ee_frame = "panda_grasptarget"', 'ee_frame = "panda_link3"',
         r"ee_frame='panda_link3' is not carried by 'panda_joint7'"),
        ('"panda_finger_joint2"]', '"panda_hand_joint"]',
         r"gripper.joints\[1\]='panda_hand_joint' is not a prismatic or revolute joint"),
        ('kind = "mimic_pair"', 'kind = "joint"', r"gripper.joints has 2 joints; kind 'joint'"),
        ('kind = "mimic_pair"', 'kind = "suction"', r"gripper.kind='suction'; valid: none"),
        ("home = [0.0, 0.028", "home = [0.0, -2.3", r"home\[1\]=-2.3 is outside panda_joint2's"),
        ("home = [0.0, 0.028, 0.0,", "home = [0.028, 0.0,", r"home has 6 values for 7 joints"),
        ("basis = [[1.0, 0.0, 0.0]", "basis = [[2.0, 0.0, 0.0]", r"orientation.basis must be a"),
        ('drive = "position"', 'drive = "hydraulic"', r"gripper.drive=.hydraulic."),
        ("hand_z = 0.022", "hand_z = 0.9", r"expert.hand_z=0.9 is out of range"),
        ('urdf = "pybullet_data:', 'urdf = "no_such_pkg:', r"no installed package 'no_such_pkg'"),
        ('description =', 'colour = "red"\ndescription =', r"unknown key\(s\) colour"),
        ('ee_frame = "panda_grasptarget"', "", r"missing key\(s\) ee_frame"),
        ('urdf = "pybullet_data:franka_panda/panda.urdf"', 'urdf = "urdfs/panda.urdf"',
         r"urdf='urdfs/panda.urdf': unknown data folder"),
    ],
)  # fmt: skip
def test_a_malformed_robot_file_names_its_key(tmp_path, old, new, message):
    assert old in PANDA
    path = tmp_path / "arm.toml"
    path.write_text(PANDA.replace(old, new, 1))
    with pytest.raises(ConfigError, match=message) as info:
        load_robot_file(path)
    text = str(info.value)
    assert "\n" not in text and text.startswith(str(path))


def test_an_unknown_robot_lists_the_shipped_ones():
    with pytest.raises(ConfigError, match="no robot 'ur5'; valid: anthro_arm, kuka_iiwa, panda"):
        load_robot("ur5")


KUKA = (data_dir("controllers") / "robots" / "kuka_iiwa.toml").read_text()


def test_a_mounted_gripper_makes_one_urdf_with_absolute_meshes_written_once():
    import xml.etree.ElementTree as ET

    spec = load_robot("kuka_iiwa")
    path = spec.urdf_path
    assert path == spec.urdf_path  # the same file, not written again
    root = ET.parse(path).getroot()
    joints = {j.get("name"): j for j in root.findall("joint")}
    mount = joints["gripper_base_mount"]
    assert (mount.find("parent").get("link"), mount.find("child").get("link")) == (
        "lbr_iiwa_link_7",
        "gripper_base",
    )
    meshes = [m.get("filename") for m in root.iter("mesh")]
    assert meshes and all(m.startswith("/") and Path(m).is_file() for m in meshes)
    assert spec.joints[-2:] == ("gripper_left_joint", "gripper_right_joint")


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('parent = "lbr_iiwa_link_7"', 'parent = "flange"', r"mount.parent='flange' is not a link"),
        ("xyz = [0.0, 0.0, 0.045]", "xyz = [0.0, 0.045]", r"mount.xyz must be 3 finite numbers"),
        ('urdf = "models/parallel_gripper/parallel_gripper.urdf"',
         'urdf = "pybullet_data:kuka_iiwa/model.urdf"', r"shared names \['lbr_iiwa_joint_1'"),
    ],
)  # fmt: skip
def test_a_malformed_mount_names_its_key(tmp_path, old, new, message):
    assert old in KUKA
    path = tmp_path / "arm.toml"
    path.write_text(KUKA.replace(old, new, 1))
    with pytest.raises(ConfigError, match=message):
        load_robot_file(path)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("upper = [0.65, 0.30, 0.35]", "upper = [0.65, 0.30, 3.5]",
         r"workspace.upper\[2\]=3.5 is out of range; valid: \[-2.0, 2.0\]"),
        ("object_low = [0.35, -0.15]", "object_low = [0.35, -0.15]\nfloor = 0",
         r"unknown key\(s\) task_region.floor"),
        ("velocity_factor = 0.8", "velocity_factor = 1.5",
         r"limits.velocity_factor=1.5 is out of range; valid: \(0.0, 1.0\]"),
        ('"panda_leftfinger", "panda_rightfinger"]\nobject', '"panda_leftfinger", "wrist"]\nobject',
         r"clearance.link_margins: panda_rightfinger not in clearance.links"),
        ("[motors.panda_joint2]", "[motors.panda_joint22]",
         r"motors must be, in order: panda_joint1, panda_joint2"),
        ("can_id = 2\n", "can_id = 1\n", r"can_id and master_id values must all be distinct"),
    ],
)  # fmt: skip
def test_a_malformed_command_layer_or_motor_table_names_its_file_and_key(
    tmp_path, old, new, message
):
    from anthro_stack.config import load_controller_config
    from anthro_stack.targets.can.config import load_can_config

    assert old in PANDA
    path = tmp_path / "arm.toml"
    path.write_text(PANDA.replace(old, new, 1))
    with pytest.raises(ConfigError, match=message) as info:
        load_controller_config(robot=str(path))
        load_can_config(robot=str(path))
    text = str(info.value)
    assert "\n" not in text and str(path) in text
