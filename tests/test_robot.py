"""The model folder and its URDF: structure, physical consistency, Menagerie-style files."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from anthro_stack.paths import data_dir
from anthro_stack.robot import format_joint_table, joint_table, parse_urdf
from tests.robots import ARM_JOINTS, JOINTS, ROBOT, urdf_path


def test_joint_table_lists_every_movable_joint():
    model = joint_table(ROBOT)
    assert model.names == JOINTS
    table = format_joint_table(model)
    for name in JOINTS:
        assert name in table
    assert all(j.type == "revolute" for j in model.joints[:7])
    assert model.joint("hand").type == "prismatic"


def test_limits_are_human_like_and_motor_like():
    model = joint_table(ROBOT)
    for j in model.joints:
        assert j.lower < j.upper
        assert 0 < j.velocity <= 10 and 0 < j.effort <= 100
    # the elbow cannot hyperextend, the forearm turns about +-90 deg
    assert model.joint("elbow_flexion").lower == 0.0
    assert model.joint("forearm_rotation").upper == pytest.approx(np.pi / 2, abs=0.01)


def _inertias():
    root = ET.parse(urdf_path()).getroot()
    for link in root.findall("link"):
        inertial = link.find("inertial")
        assert inertial is not None, f"link {link.get('name')} has no <inertial>"
        m = float(inertial.find("mass").get("value"))
        i = inertial.find("inertia").attrib
        I = np.array(
            [
                [float(i["ixx"]), float(i["ixy"]), float(i["ixz"])],
                [float(i["ixy"]), float(i["iyy"]), float(i["iyz"])],
                [float(i["ixz"]), float(i["iyz"]), float(i["izz"])],
            ]
        )
        yield link.get("name"), m, I


def test_inertias_are_physically_consistent():
    for name, m, I in _inertias():
        assert m > 0, name
        ev = np.linalg.eigvalsh(I)
        assert ev.min() > 0, f"{name}: inertia not positive definite"
        a, b, c = ev
        assert a + b >= c * (1 - 1e-9), f"{name}: principal moments break the triangle inequality"


def test_total_mass_is_plausible():
    total = sum(m for name, m, _ in _inertias() if name != "base")
    assert 3.0 < total < 10.0  # a human arm is about 5 % of body mass, 3.5-4.5 kg


def test_every_model_folder_has_readme_license_changelog():
    models = data_dir("models")
    folders = [p for p in models.iterdir() if p.is_dir()]
    assert folders
    for folder in folders:
        for name in ("README.md", "LICENSE", "CHANGELOG.md"):
            assert (folder / name).is_file(), f"{folder.name} lacks {name}"


def test_parse_rejects_a_joint_without_limits(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text(
        '<robot name="x"><link name="a"/><link name="b"/>'
        '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
        '<axis xyz="0 0 1"/></joint></robot>'
    )
    with pytest.raises(ValueError, match="no <limit>"):
        parse_urdf(bad)


def test_the_urdfs_movable_joints_are_the_joint_table_in_chain_order():
    """The URDF's revolute/prismatic joints, in file order, are the arm's seven then the hand:
    the order every array of joint values in the package is in."""
    from anthro_stack.robot import joint_table

    assert joint_table(ROBOT).names == JOINTS and JOINTS[:7] == ARM_JOINTS
