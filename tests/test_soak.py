"""Soak: a million control ticks of random and adversarial actions on both envs (slow).

No exception may escape the command layer, and the stream the guard writes must stay inside
every bound: position, and the per-tick velocity, acceleration and jerk.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import anthro_stack.envs  # noqa: F401  (registers the env ids)
from anthro_stack.bench.contact_audit import action_streams
from anthro_stack.envs import ENV_IDS


def soak(task: str, ticks: int, seed: int) -> tuple[int, dict[str, int]]:
    """Run episodes until ``ticks`` control ticks are written; returns (ticks, statuses)."""
    env = gym.make(ENV_IDS[task])
    core = env.unwrapped
    rng = np.random.default_rng(seed)
    streams = [a for _, a in action_streams(8)]
    written, statuses = 0, {}
    episode = 0
    while written < ticks:
        env.reset(seed=seed * 100_000 + episode)
        log: list = []
        core.target.log = log
        limits = core.layer.limits
        dt = core.target.dt
        kind = episode % 3
        for t in range(150):
            if kind == 0:
                a = rng.uniform(-1.0, 1.0, 4)
            elif kind == 1:
                a = streams[episode % len(streams)][t]
            else:  # random bursts of out-of-range and non-finite values
                a = rng.uniform(-3.0, 3.0, 4)
                if rng.random() < 0.05:
                    a[rng.integers(4)] = rng.choice([np.nan, np.inf, -np.inf])
            _, _, _, _, info = env.step(a)
            statuses[info["status"]] = statuses.get(info["status"], 0) + 1
        Q = np.array([c.position for c in log])
        assert np.all(Q >= limits.lower - 1e-12) and np.all(Q <= limits.upper + 1e-12)
        V = np.diff(Q, axis=0) / dt
        A = np.diff(V, axis=0) / dt
        J = np.diff(A, axis=0) / dt
        slack = 1 + 1e-5
        assert np.all(np.abs(V) <= limits.max_velocity * slack), episode
        assert np.all(np.abs(A) <= limits.max_acceleration * slack), episode
        assert np.all(np.abs(J) <= limits.max_jerk * slack), episode
        # the log is the guard's every write: each of the episode's ticks reached the motors
        assert len(log) == 150 * core.config.rates.ticks_per_action, (episode, len(log))
        written += len(log)
        episode += 1
    env.close()
    return written, statuses


def test_short_soak_runs_clean():
    """The same loop for three episodes per env, in the default suite."""
    for task in ("push", "pick_and_place"):
        _, statuses = soak(task, 3 * 150 * 20, seed=1)  # one episode of each kind
        # the loop met the guard's shaping and its refusals, not only plain ticks
        assert {"CLAMPED", "HOLD_STALE_COMMAND"} <= set(statuses), statuses


@pytest.mark.slow
@pytest.mark.parametrize("task", ["push", "pick_and_place"])
def test_a_million_ticks_without_an_exception_or_a_limit_violation(task):
    _, statuses = soak(task, 500_000, seed=2)  # 10^6 ticks over both envs
    assert {"OK", "CLAMPED", "HOLD_STALE_COMMAND"} <= set(statuses), statuses
