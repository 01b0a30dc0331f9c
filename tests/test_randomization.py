"""Perturbation profiles: loading, refusal of bad ones, determinism, and that each factor does
what it claims, measured on the env and the target it acts through."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import anthro_stack  # noqa: F401  (registers the env ids)
from anthro_stack.config import ConfigError
from anthro_stack.envs.expert import ScriptedExpert
from anthro_stack.randomization import (
    FACTORS,
    NOMINAL,
    Perturbation,
    factor_key,
    load_profile,
    profile_dir,
    profile_from_dict,
)
from tests.robots import HOME_ARM

IDS = {"push": "AnthroPush-v0", "pick_and_place": "AnthroPickAndPlace-v0"}
SHIPPED = sorted(p.stem for p in profile_dir().glob("*.toml"))


def rollout(env: gym.Env, seed: int, steps: int, task: str = "push") -> list[np.ndarray]:
    expert = ScriptedExpert(task, clip_limit=0.5)
    obs, _ = env.reset(seed=seed, options={"clip_limit": 0.5, "action_mode": "scale"})
    out = [obs["observation"].copy()]
    for _ in range(steps):
        obs, *_ = env.step(expert.act(obs).astype(np.float32))
        out.append(obs["observation"].copy())
    return out


def profile(**factors: object):
    p = NOMINAL
    for k, v in factors.items():
        p = p.with_factor(k.replace("__", "."), v)
    return p


# --- the files ----------------------------------------------------------------------------
def test_shipped_profiles_load_and_nominal_is_nominal():
    assert {"nominal", "realistic", "harsh"} <= set(SHIPPED)
    for name in SHIPPED:
        p = load_profile(name)
        assert p.name == name
        p.sample(np.random.default_rng(0))  # every drawn value is inside its valid range
    assert load_profile("nominal").is_nominal
    assert not load_profile("realistic").is_nominal


def test_every_factor_declares_unit_range_and_sweep():
    for name, f in FACTORS.items():
        assert f.metadata["doc"], name
        assert len(f.metadata["sweep"]) >= 1, name
        for v in f.metadata["sweep"]:
            Perturbation(**{name: v})  # each sweep magnitude is valid


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"encoder": {"bogus": 1.0}}, "unknown key(s) encoder.bogus; valid: position_noise_std"),
        ({"camera": {"rate": 1.0}}, "unknown key(s) camera; valid: command, description, dynamics"),
        ({"object": {"delay": {"mean": 0.05, "std": -0.01}}}, "object.delay.std=-0.01"),
        (
            {"command": {"latency": 20.0}},
            "command.latency=20.0 is out of range; valid: [0.0, 1.0] s",
        ),
        ({"object": {"delay": {"low": 0.1, "high": 0.05}}}, "low=0.1 is above high=0.05"),
        ({"motor": {"model": "hydraulic"}}, "motor.model='hydraulic'; valid: position, mit_pd"),
        ({"dynamics": {"cube_mass": {"median": 1}}}, "a table here is {low, high} or {mean, std}"),
        ({"encoder": {"quantization": True}}, "must be a number"),
    ],
)
def test_bad_profiles_are_refused_with_the_field_named(table, message):
    with pytest.raises(ConfigError) as err:
        profile_from_dict({"name": "bad", **table}, "bad.toml")
    assert message in str(err.value) and "bad.toml" in str(err.value)


def test_unknown_profile_name_lists_the_valid_ones(tmp_path):
    with pytest.raises(ConfigError, match=r"valid: .*realistic"):
        load_profile("realistik")
    bad = tmp_path / "p.toml"
    bad.write_text('name = "p"\n[object]\nrate = -1\n')
    with pytest.raises(ConfigError, match=r"p\.toml.*object\.rate=-1"):
        load_profile(bad)


# --- determinism --------------------------------------------------------------------------
@pytest.mark.parametrize("name", SHIPPED)
def test_episode_is_deterministic_per_seed_under_every_profile(name):
    env = gym.make("AnthroPickAndPlace-v0", randomization=name)
    a = rollout(env, 7, 12, "pick_and_place")
    rollout(env, 8, 5, "pick_and_place")  # whatever ran in between
    b = rollout(env, 7, 12, "pick_and_place")
    env.close()
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_nominal_profile_is_bit_identical_to_no_randomization():
    plain = gym.make("AnthroPush-v0")
    nominal = gym.make("AnthroPush-v0", randomization="nominal")
    a, b = rollout(plain, 3, 15), rollout(nominal, 3, 15)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_profile_keeps_each_seeds_cube_and_goal_and_reports_what_changed():
    plain = gym.make("AnthroPush-v0")
    noisy = gym.make("AnthroPush-v0", randomization=profile(encoder__position_noise_std=0.01))
    o1, _ = plain.reset(seed=11)
    o2, info = noisy.reset(seed=11)
    assert np.array_equal(o1["desired_goal"], o2["desired_goal"])
    assert np.array_equal(o1["achieved_goal"], o2["achieved_goal"])
    assert info["perturbation"] == {"encoder.position_noise_std": 0.01}


# --- each factor does what it claims -------------------------------------------------------
def test_object_delay_shows_as_that_lag_in_the_observed_cube():
    delay = 0.05
    env = gym.make("AnthroPush-v0", randomization=profile(object__delay=delay))
    u = env.unwrapped
    expert = ScriptedExpert("push", clip_limit=0.5)
    obs, _ = env.reset(seed=5, options={"clip_limit": 0.5, "action_mode": "scale"})
    truth: dict[int, np.ndarray] = {}
    dt = u.target.dt
    u.target.after_tick.append(lambda t: truth.__setitem__(round(t / dt), u.scene.cube_state()[0]))
    lags = []
    for _ in range(60):
        obs, *_ = env.step(expert.act(obs).astype(np.float32))
        seen = obs["observation"][12:15]  # the layout's object position
        tick = round(u.target.now() / dt)
        if tick >= 24 and np.linalg.norm(truth[tick] - truth[tick - 24]) > 0.01:  # moving
            lag = min(truth, key=lambda k: np.linalg.norm(truth[k] - seen) if k <= tick else 9)
            lags.append((tick - lag) * dt)
    assert len(lags) > 5
    assert np.median(lags) == pytest.approx(delay, abs=dt / 2)


def test_object_rate_makes_the_estimate_a_frame_stream():
    rate = 30.0
    env = gym.make("AnthroPush-v0", randomization=profile(object__rate=rate))
    u = env.unwrapped
    env.reset(seed=2)
    sensor = u.object_sensor
    taken = []
    u.target.after_tick.append(lambda t: taken.append(len(sensor.frames) and sensor.frames[-1][0]))
    for _ in range(12):
        env.step(np.array([1.0, 0.0, -1.0, 0.0], np.float32))
    frame_times = np.unique(taken)[1:]  # after the one taken at reset
    assert np.diff(frame_times) == pytest.approx(1 / rate, abs=u.target.dt)


def test_encoder_noise_and_quantization_reach_the_joint_state():
    env = gym.make("AnthroPush-v0", randomization=profile(encoder__position_noise_std=0.002))
    env.reset(seed=0)
    target = env.unwrapped.target
    true_q = env.unwrapped.scene.joint_states()[0]
    reads = np.array([target.read_state().position for _ in range(2000)])
    # motor-side noise: the arm's motors drive their joints directly, the hand's through a
    # 50 rad/m lead screw (controllers/can.toml)
    expected = np.r_[np.full(7, 0.002), 0.002 / 50.0]
    assert np.std(reads - true_q, axis=0) == pytest.approx(expected, rel=0.1)

    env = gym.make("AnthroPush-v0", randomization=profile(encoder__quantization=16.0))
    env.reset(seed=0)
    act = env.unwrapped.target.actuation
    q = env.unwrapped.target.read_state().position
    k = (q - np.array(act.position_origin)) / np.array(act.position_step)
    assert np.allclose(k, np.round(k), atol=1e-6)
    assert act.position_step[0] == pytest.approx(16 * 25.0 / 65535)  # 16 x the MIT resolution


def test_command_latency_delays_the_motion_by_whole_ticks():
    ticks = 6
    base = gym.make("AnthroPush-v0")
    late = gym.make("AnthroPush-v0", randomization=profile(command__latency=ticks / 240))
    paths = []
    for env in (base, late):
        env.reset(seed=1)
        u = env.unwrapped
        q = []
        u.target.after_tick.append(lambda t, u=u, q=q: q.append(u.scene.joint_states()[0]))
        env.step(np.array([1.0, 0.0, 0.0, 0.0], np.float32))
        paths.append(np.array(q))
    moved = [np.argmax(np.abs(p - p[0]).max(axis=1) > 1e-4) for p in paths]
    assert moved[1] - moved[0] == ticks


def test_tick_jitter_changes_each_ticks_real_duration():
    std = 0.001
    env = gym.make("AnthroPush-v0", randomization=profile(command__tick_jitter_std=std))
    env.reset(seed=4)
    times = [0.0]
    env.unwrapped.target.after_tick.append(times.append)
    for _ in range(10):
        env.step(np.zeros(4, np.float32))
    durations = np.diff(times)
    assert np.std(durations) == pytest.approx(std, rel=0.2)
    assert np.mean(durations) == pytest.approx(1 / 240, rel=0.05)
    # the physics runs at the jittered tick's step (set once per tick) and is back at the
    # nominal step once the episode's actuation is nominal again
    from anthro_stack.targets.pybullet import Actuation

    u = env.unwrapped
    physics_step = u.scene.client.getPhysicsEngineParameters()["fixedTimeStep"]
    assert physics_step == pytest.approx(durations[-1] / u.target.steps)
    assert physics_step != u.scene.config.time_step
    u.target.configure(Actuation(), np.random.default_rng(0))
    assert u.scene.client.getPhysicsEngineParameters()["fixedTimeStep"] == u.scene.config.time_step


def test_dynamics_factors_build_the_scene_they_name():
    p = profile(
        dynamics__cube_mass=0.3,
        dynamics__cube_size=0.06,
        dynamics__cube_friction=0.9,
        dynamics__table_height_offset=0.02,
        dynamics__link_mass_scale=1.25,
    )
    env = gym.make("AnthroPush-v0", randomization=p)
    nominal = gym.make("AnthroPush-v0")
    obs, _ = env.reset(seed=3)
    nominal.reset(seed=3)
    s, s0 = env.unwrapped.scene, nominal.unwrapped.scene
    c = s.client
    mass, friction = c.getDynamicsInfo(s.cube, -1)[:2]
    assert (mass, friction) == pytest.approx((0.3, 0.9))
    assert c.getCollisionShapeData(s.cube, -1)[0][3] == pytest.approx((0.06,) * 3)
    assert obs["achieved_goal"][2] == pytest.approx(0.02 + 0.03)  # on the raised table
    link = s.joint_index["elbow_flexion"]
    assert c.getDynamicsInfo(s.robot, link)[0] == pytest.approx(
        1.25 * s0.client.getDynamicsInfo(s0.robot, link)[0]
    )


def test_mit_pd_motor_holds_still_and_tracks():
    env = gym.make("AnthroPush-v0", randomization=profile(motor__model="mit_pd"))
    env.reset(seed=1)
    u = env.unwrapped
    for _ in range(12):  # 1 s to settle
        env.step(np.zeros(4, np.float32))
    errors = []
    for _ in range(12):  # then 1 s of holding, the arm tracking what the guard writes
        env.step(np.zeros(4, np.float32))
        errors.append(np.abs(u.layer.guard.q - u.scene.joint_states()[0])[:7].max())
    assert max(errors) < 0.03
    assert u.layer.guard.fault is None


def _torque(tau_ff, vm, friction=0.0, inertia=None, h=1 / 960):  # type: ignore[no-untyped-def]
    """mit_torque of a pure feed-forward command (no PD) at velocities ``vm``."""
    from anthro_stack.sim.motors import MitCommand, MitModel, mit_torque

    n, zero = len(tau_ff), np.zeros(len(tau_ff))
    tmax, w0 = np.full(n, 10.0), np.full(n, 2.0)
    inertia = np.full(n, 0.1) if inertia is None else inertia
    model = MitModel(zero, zero, tmax, w0, friction, inertia)
    return mit_torque(MitCommand(zero, zero, np.asarray(tau_ff, float)), zero, vm, model, h)


def test_torque_speed_envelope():
    v = np.array([0.0, 1.0, 1.0, 3.0, 0.0])
    tau = np.array([10.0, 10.0, -10.0, 10.0, 25.0])
    # at rest all of it; at half the no-load speed half of it when driving, all when braking;
    # nothing beyond the no-load speed; never more than the torque limit
    np.testing.assert_allclose(_torque(tau, v), [10.0, 5.0, -10.0, 0.0, 10.0])


def test_coulomb_friction_opposes_the_motion_and_stops_no_more_than_its_share():
    """Friction f opposes the velocity; at low speed it is only what stops FRICTION_STOP of the
    speed within the substep (no chatter through zero)."""
    from anthro_stack.sim.motors import FRICTION_STOP

    h, inertia, f = 1 / 960, np.full(3, 0.1), 0.2
    v = np.array([1.0, -1.0, 1e-3])
    got = _torque(np.zeros(3), v, friction=f, inertia=inertia, h=h)
    small = FRICTION_STOP * 0.1 * 1e-3 / h
    assert small < f
    np.testing.assert_allclose(got, [-f, f, -small])


def test_mit_motors_cannot_drive_a_joint_past_its_no_load_speed():
    """A large step under the MIT law at full torque: the joint's speed stays below the
    no-load speed (NO_LOAD_SPEED x its URDF limit), where without the envelope the PD would
    keep accelerating it."""
    from anthro_stack.sim import Scene
    from anthro_stack.sim.motors import NO_LOAD_SPEED, MitMotors

    with Scene() as scene:
        q0 = np.array([*HOME_ARM, 0.04])
        scene.reset_joints(q0)
        scene.release_motors()
        effort = scene.effort
        motors = MitMotors(scene, effort)
        target = q0.copy()
        target[4] += 1.5  # forearm_rotation, a light joint with a strong motor
        peak = 0.0
        for _ in range(120):
            motors.advance(target, np.zeros(8), motors.kp_cap, motors.kd_cap, np.zeros(8), 1 / 240)
            peak = max(peak, abs(scene.joint_states()[1][4]))
        assert peak <= NO_LOAD_SPEED * scene.max_velocity[4] * 1.02
        assert peak > 0.5 * scene.max_velocity[4]  # it did move fast


def test_friction_slows_a_limp_joint():
    # through the same target: with friction and the MIT law at kp = kd = 0 nothing but
    # gravity, damping and friction act, so friction must slow the fall
    fall = []
    for friction in (0.0, 2.0):
        p = profile(motor__model="mit_pd", motor__kp_scale=0.1, motor__kd_scale=0.1)
        p = p.with_factor("dynamics.joint_friction", friction)
        env = gym.make("AnthroPush-v0", randomization=p)
        env.reset(seed=0)
        u = env.unwrapped
        q0 = u.scene.joint_states()[0]
        env.step(np.zeros(4, np.float32))
        fall.append(np.abs(u.scene.joint_states()[0] - q0).max())
    assert fall[1] < fall[0]


def test_perturbation_changed_names_profile_keys():
    p = dataclasses.replace(Perturbation(), object_delay=0.04, motor_model="mit_pd")
    assert p.changed() == {"object.delay": 0.04, "motor.model": "mit_pd"}
    assert factor_key("dynamics_cube_mass") == "dynamics.cube_mass"


# --- training and the model card ----------------------------------------------------------
def test_a_training_run_refuses_an_unknown_profile_before_it_starts(tmp_path):
    from anthro_stack.rl.config import RandomizationConfig, TrainConfig
    from anthro_stack.runs import train_run

    cfg = TrainConfig(randomization=RandomizationConfig(profile="realistik"))
    with pytest.raises(ConfigError, match="no randomization profile 'realistik'"):
        train_run(cfg, 0, tmp_path / "run", tmp_path)
    assert not (tmp_path / "run").exists()


def test_model_card_names_the_training_profile_and_the_robustness_summary(tmp_path):
    from anthro_stack import robustness
    from anthro_stack.export.card import write_model_card

    rows = [
        robustness.Row(robustness.Condition("nominal", NOMINAL), 4, 1.0, -20.0, 19.0),
        robustness.Row(
            robustness.Condition("object.delay=0.1", NOMINAL, "object.delay", 0.1),
            4,
            0.5,
            -40.0,
            30.0,
        ),
        robustness.Row(robustness.Condition("profile realistic", NOMINAL), 4, 0.75, -30, 25),
    ]
    robustness.write_report(rows, tmp_path / "robustness", "push, policy p")
    assert (tmp_path / "robustness" / "robustness.png").stat().st_size > 0
    meta = {
        "task": "push",
        "network": {"kind": "mlp", "input_size": 28},
        "action": {"clip_limit": 0.1},
        "rates": {},
        "robot": {"name": "anthro_arm", "joints_sha256": "0" * 64},
        "training": {"config": {"randomization": {"profile": "realistic"}}},
    }
    card = write_model_card(tmp_path, meta, [1, 2], [True, False], "cmd").read_text()
    assert "randomization profile `realistic`" in card
    assert "| profile realistic | 75 % | -30.0 |" in card
    assert "object.delay=0.1" not in card  # the per-factor table stays in robustness.md


def test_comparison_puts_policies_side_by_side_on_whole_profiles():
    from anthro_stack import robustness

    def rows(nominal: float, realistic: float) -> list:
        c = robustness.Condition
        return [
            robustness.Row(c("nominal", NOMINAL), 10, nominal, -20.0, 19.0),
            robustness.Row(c("object.delay=0.1", NOMINAL, "object.delay", 0.1), 10, 0.1, -90, 9),
            robustness.Row(c("profile realistic", NOMINAL), 10, realistic, -30.0, 25.0),
        ]

    table = robustness.comparison({"a": rows(1.0, 0.8), "b": rows(0.9, 0.95)})
    assert "| profile realistic | 80 % (-30.0) | 95 % (-30.0) |" in table
    assert "object.delay" not in table


def test_motor_only_factors_need_the_mit_model_and_are_swept_on_it():
    from anthro_stack import robustness

    with pytest.raises(ConfigError, match=r'acts only under motor\.model = "mit_pd"'):
        profile_from_dict({"name": "p", "dynamics": {"joint_friction": 0.1}}, "p.toml")
    sweep = robustness.conditions(["dynamics.joint_friction", "object.delay"], [])
    motors = {c.factor: c.profile.sample(np.random.default_rng(0)).motor_model for c in sweep[1:]}
    assert motors == {"dynamics.joint_friction": "mit_pd", "object.delay": "position"}
