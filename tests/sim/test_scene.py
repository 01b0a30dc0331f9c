"""The model loads identically in PyBullet, Pinocchio and PlaCo; the scene holds its pose."""

from __future__ import annotations

import contextlib
import os
import tempfile

import numpy as np
import pinocchio as pin
import placo

from anthro_stack.paths import urdf_path
from anthro_stack.robot import HOME_ARM, JOINTS, load_arm_model
from anthro_stack.sim import Scene


@contextlib.contextmanager
def capture_fd_output():
    """Capture what C code writes to stdout/stderr (PyBullet prints warnings there)."""
    captured: dict[str, str] = {}
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        saved = [os.dup(1), os.dup(2)]
        try:
            os.dup2(tmp.fileno(), 1)
            os.dup2(tmp.fileno(), 2)
            yield captured
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            tmp.seek(0)
            captured["text"] = tmp.read().decode(errors="replace")


def test_three_loaders_agree_on_joints_and_limits():
    model = load_arm_model()
    pmodel = pin.buildModelFromUrdf(str(urdf_path()))
    assert tuple(pmodel.names[1:]) == JOINTS
    np.testing.assert_allclose(pmodel.lowerPositionLimit, model.lower(JOINTS))
    np.testing.assert_allclose(pmodel.upperPositionLimit, model.upper(JOINTS))
    np.testing.assert_allclose(pmodel.velocityLimit, model.max_velocity(JOINTS))

    robot = placo.RobotWrapper(str(urdf_path()), placo.Flags.ignore_collisions)
    assert tuple(robot.joint_names()) == JOINTS
    for j in model.joints:
        lo, hi = robot.get_joint_limits(j.name)
        assert (lo, hi) == (j.lower, j.upper)

    with Scene() as scene:
        c = scene.client
        infos = [c.getJointInfo(scene.robot, scene.joint_index[n]) for n in JOINTS]
        assert [i[1].decode() for i in infos] == list(JOINTS)
        for info, j in zip(infos, model.joints, strict=True):
            assert (info[8], info[9], info[11], info[10]) == (
                j.lower,
                j.upper,
                j.velocity,
                j.effort,
            )


def test_ee_forward_kinematics_agree_pybullet_pinocchio(kin, rng):
    with Scene() as scene:
        worst = 0.0
        for _ in range(200):
            q = kin.lower + (kin.upper - kin.lower) * rng.random(7)
            scene.reset_joints(np.r_[q, rng.uniform(0, 0.08)])
            p_bullet, quat = scene.link_pose("ee")
            T = kin.frame_pose(q)
            worst = max(worst, float(np.abs(p_bullet - T.translation).max()))
            R_bullet = pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix()
            np.testing.assert_allclose(R_bullet, T.rotation, atol=1e-6)
        assert worst < 1e-6


def test_scene_holds_home_pose_for_two_seconds_without_warnings():
    with capture_fd_output() as out:
        scene = Scene(with_cube=True)
        q_home = np.array([*HOME_ARM, 0.04])
        scene.reset_joints(q_home)
        p0, _ = scene.link_pose("ee")
        for _ in range(480):
            scene.set_position_targets(q_home, position_gain=0.1, velocity_gain=1.0)
            scene.step()
        p1, _ = scene.link_pose("ee")
        q1, _ = scene.joint_states()
        scene.close()
    assert np.linalg.norm(p1 - p0) < 1e-3
    assert np.abs(q1 - q_home).max() < 1e-2
    assert "warning" not in out["text"].lower(), out["text"]
    assert "error" not in out["text"].lower(), out["text"]


def test_render_gives_an_image():
    with Scene(with_cube=True) as scene:
        img = scene.render(width=64, height=48)
    assert img.shape == (48, 64, 3) and img.dtype == np.uint8
    assert img.std() > 1.0  # not a blank frame
