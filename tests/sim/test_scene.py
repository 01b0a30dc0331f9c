"""The model loads identically in PyBullet, Pinocchio and PlaCo; the scene holds its pose."""

from __future__ import annotations

import contextlib
import os
import tempfile

import numpy as np
import pinocchio as pin
import placo
import pytest

from anthro_stack.robot import joint_table
from anthro_stack.sim import Scene, SceneConfig
from tests.robots import HOME_ARM, JOINTS, ROBOT, urdf_path

UNMERGED = SceneConfig(merge_fixed_links=False)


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
    model = joint_table(ROBOT)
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
    with Scene(UNMERGED) as scene:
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
        scene = Scene(UNMERGED, with_cube=True)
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


def test_merged_scene_is_the_same_arm_with_fewer_links(kin, rng):
    """Merging the fixed links keeps every movable joint, the total mass and the frames of the
    links it keeps; the merged frames are the kinematics' business (and say so)."""
    with Scene() as merged, Scene(UNMERGED) as full:
        assert list(merged.joint_index) == list(full.joint_index)  # names, in order
        assert len(merged.link_index) == 8 and len(full.link_index) == 13

        def mass(scene: Scene) -> float:
            c = scene.client
            return sum(
                c.getDynamicsInfo(scene.robot, i)[0]
                for i in range(-1, 13)
                if i < c.getNumJoints(scene.robot)
            )

        assert abs(mass(merged) - mass(full)) < 1e-9
        for _ in range(50):
            q = np.r_[kin.lower + (kin.upper - kin.lower) * rng.random(7), rng.uniform(0, 0.08)]
            merged.reset_joints(q)
            full.reset_joints(q)
            for link in ("palm", "thumb", "forearm"):
                for a, b in zip(merged.link_pose(link), full.link_pose(link), strict=True):
                    # PyBullet keeps a link frame as an offset of its (merged) centre of mass,
                    # so the frame round-trips through different numbers: ~1e-8 m apart.
                    np.testing.assert_allclose(a, b, atol=1e-7)
        with pytest.raises(KeyError, match="merge_fixed_links"):
            merged.link_pose("ee")


def test_loading_a_merged_scene_prints_nothing(capfd):
    with Scene(with_cube=True) as scene:
        scene.rebuild()
    out, err = capfd.readouterr()
    assert "merge" not in out + err


def test_render_gives_an_image():
    with Scene(with_cube=True) as scene:
        img = scene.render(width=64, height=48)
    assert img.shape == (48, 64, 3) and img.dtype == np.uint8
    assert img.std() > 1.0  # not a blank frame


def _pad_under_load(config: SceneConfig, force: float) -> float:
    """The hand held at 40 mm, ``force`` [N] pushing the thumb pad open along the joint axis
    for 0.2 s, read every tick as a target does: where the pad ended [m]."""
    import pybullet as p

    scene = Scene(config)
    q0 = np.array([*HOME_ARM, 0.04])
    scene.reset_joints(q0)
    scene.engage_position_motors(q0)
    for _ in range(48):
        scene.joint_states()
        scene.set_position_targets(q0, 0.1, 1.0)
        p.applyExternalForce(
            scene.robot, scene.hand_index, [force, 0.0, 0.0], [0.0, 0.0, 0.0], p.LINK_FRAME,
            physicsClientId=scene._cid,
        )  # fmt: skip
        scene.step()
    q = float(scene.joint_states()[0][-1])
    scene.close()
    return q


def test_the_hand_holds_a_cube_impact_force_as_a_lead_screw_does():
    """100 N on a pad at rest (the cube's impacts measured 90-100 N) moves it less than 1 mm;
    with only the 30 N drive as the cap it is knocked open."""
    assert abs(_pad_under_load(SceneConfig(), 100.0) - 0.04) < 0.001
    assert abs(_pad_under_load(SceneConfig(hand_holding_force=30.0), 100.0) - 0.04) > 0.005


def _grasp_squeeze(config: SceneConfig) -> tuple[bool, float]:
    """The scripted pick-and-place expert on seed 0 in a scene of ``config``: (success, the
    median normal force of the thumb pad on the cube over the steps it touches it [N])."""
    import dataclasses

    import gymnasium as gym
    import pybullet as p

    from anthro_stack.envs import ENV_IDS
    from anthro_stack.envs.expert import ScriptedExpert

    env = gym.make(ENV_IDS["pick_and_place"])
    u = env.unwrapped
    scene = u.scene  # type: ignore[attr-defined]
    scene.config = dataclasses.replace(scene.config, **dataclasses.asdict(config))
    # the drive model alone: without the hand's keep-out from the cube (with it, the palm stays
    # 3 mm over the cube's top while the pads close, and on this seed the squeeze was 17.3 N
    # against 10.8 N; docs/command_layer.md)
    u.config = dataclasses.replace(  # type: ignore[attr-defined]
        u.config,  # type: ignore[attr-defined]
        clearance=dataclasses.replace(u.config.clearance, object_links=()),  # type: ignore[attr-defined]
    )
    agent = ScriptedExpert("pick_and_place")
    options = {"clip_limit": agent.clip_limit, "action_mode": agent.action_mode}
    obs, _ = env.reset(seed=0, options=options)  # rebuilds the scene with that config
    forces = []
    for _ in range(150):
        obs, _, _, _, info = env.step(agent.act_obs(obs).astype(np.float32))
        contacts = p.getContactPoints(
            bodyA=scene.robot, bodyB=scene.cube, linkIndexA=scene.hand_index,
            physicsClientId=scene._cid,
        )  # fmt: skip
        forces.append(sum(c[9] for c in contacts))
    env.close()
    f = np.array(forces)
    return bool(info["is_success"]), float(np.median(f[f > 1.0]))


def test_the_grasp_squeezes_with_the_drive_not_with_the_holding_force():
    """A pad stalled on the cube presses with the 30 N drive: the grasp's squeeze with the
    holding force on is within 50 % of the squeeze with 30 N as the only cap (measured:
    13.2 against 10.6 N)."""
    ok_screw, screw = _grasp_squeeze(SceneConfig())
    ok_drive, drive = _grasp_squeeze(SceneConfig(hand_holding_force=30.0))
    assert ok_screw and ok_drive
    assert drive > 1.0 and screw <= 1.5 * drive, (screw, drive)


def test_hand_holding_force_is_range_checked():
    with pytest.raises(
        ValueError,
        match=r"SceneConfig.hand_holding_force=0.0 is out of range; valid: \[1.0, 10000.0\]",
    ):
        SceneConfig(hand_holding_force=0.0)


def test_the_cube_gets_the_configured_friction_and_keeps_it_through_a_reset_in_place():
    config = SceneConfig(cube_spinning_friction=0.002, cube_rolling_friction=0.0)
    with Scene(config, with_cube=True) as scene:
        for _ in range(2):
            info = scene.client.getDynamicsInfo(scene.cube, -1)
            # (mass, lateral, inertia, inertial frame x2, restitution, rolling, spinning, ...)
            assert (info[1], info[6], info[7]) == (0.6, 0.0, 0.002)
            scene.rebuild()
    with pytest.raises(ValueError, match=r"SceneConfig.cube_rolling_friction=-0.1 is out"):
        SceneConfig(cube_rolling_friction=-0.1)


def test_a_scene_without_visual_shapes_has_the_same_physics_and_refuses_to_render():
    rng = np.random.default_rng(11)
    q0 = np.array([*HOME_ARM, 0.04])
    with Scene(with_cube=True) as seen, Scene(with_cube=True, visuals=False) as unseen:
        for scene in (seen, unseen):
            scene.rebuild()
            scene.reset_joints(q0)
            scene.engage_position_motors(q0)
        for k in range(300):
            command = q0 + rng.normal(0.0, 0.05, 8) * np.r_[np.ones(7), 0.2]
            for scene in (seen, unseen):
                scene.set_position_targets(command, 0.1, 1.0)
                scene.step()
            assert seen.joint_states()[0].tolist() == unseen.joint_states()[0].tolist(), k
            assert [x.tolist() for x in seen.cube_state()] == [
                x.tolist() for x in unseen.cube_state()
            ], k
        assert seen.render(width=8, height=6).shape == (6, 8, 3)
        with pytest.raises(RuntimeError, match="visuals=True"):
            unseen.render()


def _episodes(env, episodes: int, seed: int) -> list[list[float]]:
    """Observations and rewards of ``episodes`` episodes of actions that push down and sweep
    (the hand on the table and against the cube)."""
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        for t in range(40):
            a = rng.uniform(-1.0, 1.0, 4)
            a[2] = -1.0 if t < 15 else a[2]
            obs, r, *_ = env.step(a)
            rows.append([*obs["observation"].tolist(), *obs["achieved_goal"].tolist(), r])
    return rows


@pytest.mark.parametrize("env_id", ["AnthroPush-v0", "AnthroPickAndPlace-v0"])
def test_a_reset_in_place_gives_a_full_rebuilds_episodes(env_id):
    """Episodes after episodes that pressed the hand on the table and pushed the cube: with the
    world reset in place, bit for bit those of a world rebuilt from the URDF every reset."""
    import functools

    import gymnasium as gym

    import anthro_stack.envs  # noqa: F401

    in_place = gym.make(env_id, disable_env_checker=True)
    full = gym.make(env_id, disable_env_checker=True)
    scene = full.unwrapped.scene
    scene.rebuild = functools.partial(Scene.rebuild, scene, full=True)
    builds = in_place.unwrapped.scene.builds
    a, b = _episodes(in_place, 4, 11), _episodes(full, 4, 11)
    assert in_place.unwrapped.scene.builds == builds + 4  # (a reset in place counts as a build)
    assert np.array(a).tolist() == np.array(b).tolist()
    assert np.signbit(np.array(a)).tolist() == np.signbit(np.array(b)).tolist()


@pytest.mark.slow  # 22 expert episodes; the default suite has the parallel collection's check
def test_an_expert_episode_is_the_same_after_a_history_of_expert_episodes():
    """Seed 642 of the Pick-and-Place expert after the 20 episodes a second collection worker
    runs before it, and first in a new env: the same actions. Without the reset's physics step
    of the arm alone (``Scene._reset_in_place``) they differed from the second action on (the
    arm's solver state from the history changed where the solver stopped on the cube's first
    contacts); a full rebuild or reloading the arm made them equal too."""
    from anthro_stack.envs.dataset import DatasetKey, _make_expert, run_expert_episode

    env, expert = _make_expert(DatasetKey("pick_and_place"))
    alone = np.array(run_expert_episode(env, expert, 642)[1])
    env.close()
    env, expert = _make_expert(DatasetKey("pick_and_place"))
    for seed in range(600, 642):
        if seed % 4 in (2, 3):
            run_expert_episode(env, expert, seed)
    after = np.array(run_expert_episode(env, expert, 642)[1])
    env.close()
    assert after.tolist() == alone.tolist()


def test_a_reset_in_place_leaves_no_bodies_behind_and_changed_dynamics_rebuild():
    with Scene(with_cube=True) as scene:
        bodies = scene.client.getNumBodies()
        scene.add_goal_marker(np.array([0.4, 0.0, 0.1]), 0.025)
        scene.rebuild()
        assert scene.client.getNumBodies() == bodies and scene.cube == 2
        mass = scene.client.getDynamicsInfo(scene.robot, 3)[0]
        scene.scale_arm_dynamics(mass_scale=1.5)
        assert scene.client.getDynamicsInfo(scene.robot, 3)[0] == pytest.approx(1.5 * mass)
        scene.rebuild()  # (changed dynamics: loaded from the URDF again)
        assert scene.client.getDynamicsInfo(scene.robot, 3)[0] == mass


def test_euler_angles_refuse_a_quaternion_of_another_shape():
    with Scene() as scene, pytest.raises(ValueError, match="quaternion must have shape"):
        scene.euler(np.zeros(3))
