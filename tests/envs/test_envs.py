"""Env ids: gymnasium's checker, determinism, vectorized reward, layout, rendering, expert."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import anthro_stack.envs
from anthro_stack.envs import ENV_IDS
from anthro_stack.envs.expert import ScriptedExpert
from anthro_stack.envs.layout import layout_dict, observation_fields, observation_size, slices

IDS = sorted(ENV_IDS.items())


@pytest.fixture(scope="module", params=IDS, ids=[i for _, i in IDS])
def env(request):
    task, env_id = request.param
    e = gym.make(env_id)
    yield task, e
    e.close()


def test_ids_are_generated_from_the_task_table():
    assert set(ENV_IDS.values()) == {"AnthroPush-v0", "AnthroPickAndPlace-v0"}
    for env_id in ENV_IDS.values():
        assert gym.spec(env_id).max_episode_steps == anthro_stack.envs.MAX_EPISODE_STEPS


def test_gymnasium_check_env(env):
    _, e = env
    check_env(e.unwrapped, skip_render_check=True)


def test_seeded_reset_and_actions_are_bit_identical(env):
    _, e = env
    actions = np.random.default_rng(0).uniform(-1, 1, (12, 4)).astype(np.float32)

    def rollout():
        obs, _ = e.reset(seed=123)
        out = [obs["observation"].copy()]
        for a in actions:
            obs, *_ = e.step(a)
            out.append(obs["observation"].copy())
        return np.array(out)

    first = rollout()
    e.reset(seed=7)  # a different history in between
    for a in actions[::-1]:
        e.step(a)
    second = rollout()
    assert np.array_equal(first, second)


def test_vectorized_reward_equals_per_sample(env, rng):
    _, e = env
    ag = rng.uniform(-0.1, 0.1, (64, 3))
    g = ag + rng.normal(0, 0.04, (64, 3))
    batch = e.unwrapped.compute_reward(ag, g, None)
    single = np.array([e.unwrapped.compute_reward(a, b, None) for a, b in zip(ag, g, strict=True)])
    np.testing.assert_array_equal(batch, single)
    assert set(np.unique(batch)) <= {-1.0, 0.0}


def test_one_goal_distance_is_numpys_number(rng):
    from anthro_stack.envs.tasks.base import goal_distance

    scale = 10.0 ** rng.integers(-4, 2, (5000, 1))
    a, b = rng.standard_normal((5000, 3)) * scale, rng.standard_normal((5000, 3)) * 0.1
    batch = goal_distance(a, b)  # numpy's norm over the last axis
    for i in range(len(a)):
        one = goal_distance(a[i], b[i])  # a pair of 3-vectors: Python's floats
        assert one == batch[i] == np.linalg.norm(a[i] - b[i], axis=-1)
        assert type(one) is np.float64


def test_one_steps_reward_is_the_batch_reward():
    from anthro_stack.envs.tasks.base import Task

    batch = Task.reward_of(np.array([True, False]))
    for flag, expected in zip((np.bool_(True), np.bool_(False)), batch, strict=True):
        one = Task.reward_of(flag)  # a step's answer: no arrays
        assert type(one) is np.float32 and one == expected
        assert np.signbit(one) == np.signbit(expected)  # -0.0 on success, as the batch's


def test_success_flag_consistent_with_reward_and_layout(env):
    task, e = env
    obs, info = e.reset(seed=5)
    assert not info["is_success"]  # a goal is never satisfied at reset
    n = observation_size(task)
    assert obs["observation"].shape == (n,)
    sl = slices(observation_fields(task))
    np.testing.assert_array_equal(obs["observation"][sl["object_position"]], obs["achieved_goal"])
    rel = obs["observation"][sl["object_relative_position"]]
    np.testing.assert_allclose(rel, obs["achieved_goal"] - obs["observation"][sl["ee_position"]])
    for _ in range(3):
        obs, r, term, _, info = e.step(e.action_space.sample())
        assert (r == 0.0) == info["is_success"]
        assert not term
    layout = layout_dict(task)
    assert layout["policy_input_size"] == n + 3
    assert (n + 3 == 30) if task == "push" else (n + 3 == 31)


def test_clip_limit_option_and_validation(env):
    _, e = env
    e.reset(seed=0, options={"clip_limit": 0.1})
    assert e.unwrapped.layer.clip_limit == 0.1
    with pytest.raises(ValueError, match="clip limit"):
        e.reset(seed=0, options={"clip_limit": 3.0})
    with pytest.raises(ValueError, match="unknown reset option"):
        e.reset(seed=0, options={"clip": 0.1})


def test_render_rgb_array():
    e = gym.make("AnthroPush-v0", render_mode="rgb_array")
    e.reset(seed=0)
    img = e.render()
    assert img.ndim == 3 and img.shape[2] == 3 and img.std() > 1
    e.close()


def test_raw_mode_is_selectable_and_off_by_default():
    e = gym.make("AnthroPush-v0")
    assert e.unwrapped.raw is False
    r = gym.make("AnthroPush-v0", raw=True)
    r.reset(seed=0)
    assert r.unwrapped.layer.raw is True
    r.step(np.zeros(4, np.float32))
    e.close()
    r.close()


@pytest.mark.parametrize(
    "task,seeds", [("push", [1000, 1001, 1003]), ("pick_and_place", [1000, 1001, 1002])]
)
def test_expert_succeeds_on_fixed_seeds(task, seeds):
    e = gym.make(ENV_IDS[task])
    expert = ScriptedExpert(task, e.unwrapped.clip_limit)
    for seed in seeds:
        obs, _ = e.reset(seed=seed)
        expert.reset()
        for _ in range(150):
            obs, _, _, _, info = e.step(expert.act(obs))
        assert info["is_success"], (task, seed)
    e.close()


@pytest.mark.slow
@pytest.mark.parametrize("task,target", [("push", 0.95), ("pick_and_place", 0.90)])
def test_expert_full_rate(task, target):
    from anthro_stack import deploy

    assert deploy.run(task, "expert", 500, 5000).success_rate >= target


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_is_refused_not_run_at_full_speed(bad):
    env = gym.make("AnthroPush-v0")
    env.reset(seed=3)
    _, _, _, _, info = env.step(np.array([0.0, 0.0, 0.0, 0.0]))
    q_before = env.unwrapped.scene.joint_states()[0]
    _, _, _, _, info = env.step(np.array([bad, 0.0, 0.0, 0.0]))
    assert info["action_refused"] and info["status"] == "HOLD_STALE_COMMAND"
    q_after = env.unwrapped.scene.joint_states()[0]
    assert np.abs(q_after - q_before)[:7].max() < 0.02  # held, not driven at full speed
    _, _, _, _, info = env.step(np.array([3.0, 0.0, 0.0, 0.0]))
    assert info["action_saturated"] and not info["action_refused"]
    env.close()


def _replay(mode: str, limit: float, actions: np.ndarray) -> np.ndarray:
    env = gym.make("AnthroPush-v0")
    obs, _ = env.reset(seed=11, options={"clip_limit": limit, "action_mode": mode})
    hand = [obs["observation"][:3]]
    for a in actions:
        obs, *_ = env.step(a)
        hand.append(obs["observation"][:3])
    env.close()
    return np.array(hand)


def test_clip_mode_keeps_a_stored_action_meaningful_across_a_limit_change():
    """Actions stored at the paper's first limit (0.5 m) replay to the same hand motion after
    it narrows to 0.1 m in "clip" mode (metres, clipped); in "scale" mode they move 5x less."""
    rng = np.random.default_rng(0)
    stored = rng.uniform(-0.06, 0.06, (12, 4)).astype(np.float32)  # inside both limits [m]
    before = _replay("clip", 0.5, stored)
    after = _replay("clip", 0.1, stored)
    np.testing.assert_array_equal(before, after)
    scaled_before = _replay("scale", 0.5, stored)
    scaled_after = _replay("scale", 0.1, stored)
    moved = lambda h: np.linalg.norm(h[-1] - h[0])  # noqa: E731
    assert moved(scaled_after) < 0.5 * moved(scaled_before)


def test_clip_mode_clips_in_metres_and_reports_saturation():
    env = gym.make("AnthroPush-v0")
    env.reset(seed=3, options={"clip_limit": 0.1, "action_mode": "clip"})
    _, _, _, _, info = env.step(np.array([0.05, 0.0, 0.0, 0.0]))
    assert not info["action_saturated"]
    _, _, _, _, info = env.step(np.array([0.3, 0.0, 0.0, 0.0]))  # beyond 0.1 m: clipped
    assert info["action_saturated"]
    with pytest.raises(ValueError, match="action_mode"):
        env.reset(seed=3, options={"action_mode": "stretch"})
    env.close()


def test_command_state_observation_is_the_guard_stream_against_the_measurement():
    from anthro_stack.envs.layout import layout_dict, observation_fields, observation_size, slices

    env = gym.make("AnthroPush-v0", command_state=True)
    obs, _ = env.reset(seed=5)
    assert obs["observation"].shape == (observation_size("push", True),) == (51,)
    assert layout_dict("push", True)["command_state"] is True
    for _ in range(2):
        obs, *_ = env.step(np.array([1.0, 0.0, 0.0, 0.0]))
    core = env.unwrapped
    sl = slices(observation_fields("push", True))
    q, qd = core.scene.joint_states()
    g = core.layer.guard
    o = obs["observation"]
    np.testing.assert_allclose(o[sl["command_position_error"]], g.q - q)
    np.testing.assert_allclose(o[sl["command_velocity_error"]], g.v - qd)
    np.testing.assert_allclose(o[sl["command_acceleration"]], g.a)
    plain = gym.make("AnthroPush-v0")
    p, _ = plain.reset(seed=5)
    np.testing.assert_array_equal(obs["observation"][:27].shape, p["observation"].shape)
    env.close(), plain.close()


def test_the_command_layer_keeps_off_the_cube_where_the_observation_puts_it():
    """What the hand keeps off (``[clearance] object_links``) is the cube as the policy sees
    it: under the realistic profile's camera (late and noisy) the observed position, not
    PyBullet's, at the nominal size even where the profile changes the cube's."""
    env = gym.make(ENV_IDS["push"], randomization="realistic")
    obs, _ = env.reset(seed=3)
    sl = slices(observation_fields("push"))
    core = env.unwrapped
    for _ in range(3):
        obs, *_ = env.step(np.array([0.5, 0.0, -0.5, 0.0], dtype=np.float32))
        seen = obs["observation"][sl["object_position"]]
        np.testing.assert_array_equal(core._object.center, seen)
        assert not np.array_equal(seen, core.scene.cube_state()[0])
        assert core._object.half_extents == (core._scene_base.cube_size / 2,) * 3
    env.close()


def _perturbed(camera: bool):
    from anthro_stack.randomization import load_profile

    p = load_profile("realistic").with_factor("motor.model", "position")
    if not camera:
        for name in ("object.position_noise_std", "object.orientation_noise_std",
                     "object.rate", "object.delay"):  # fmt: skip
            p = p.with_factor(name, 0.0)
    return p


@pytest.mark.parametrize(
    ("env_id", "camera"),
    [*((env_id, None) for env_id in sorted(ENV_IDS.values())),
     ("AnthroPush-v0", True), ("AnthroPush-v0", False)],
    ids=[*sorted(ENV_IDS.values()), "perturbed", "perturbed-exact-camera"],
)  # fmt: skip
def test_a_built_env_compiles_nothing_in_its_control_loop(env_id, camera, compiled_specializations):
    """Every kernel an episode calls is compiled (or loaded from numba's cache) when the env
    and its command layer are built, with the types the loop passes: stepping, resetting and
    stepping again compile nothing (a compilation inside the loop stalls it for seconds the
    first time on a machine, the motors' timeout is tens of ms). Nominal and perturbed (the
    position motors), in one process."""
    env = gym.make(env_id, randomization=None if camera is None else _perturbed(camera))
    env.reset(seed=0)
    env.action_space.seed(0)
    before = compiled_specializations()
    for i in range(60):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc or i == 30:
            env.reset()
    assert compiled_specializations() == before
    env.close()
