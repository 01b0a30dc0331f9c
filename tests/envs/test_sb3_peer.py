"""A peer client: Stable-Baselines3's HerReplayBuffer + DDPG runs on each id (slow)."""

from __future__ import annotations

import gymnasium as gym
import pytest

import anthro_stack.envs  # noqa: F401

sb3 = pytest.importorskip("stable_baselines3")


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ["AnthroPush-v0", "AnthroPickAndPlace-v0"])
def test_sb3_ddpg_her_runs(env_id):
    from anthro_stack.bench.train_throughput import sb3_ddpg_her

    env = gym.make(env_id)
    model = sb3_ddpg_her(env, learning_starts=160, buffer_size=2000, batch_size=32)
    model.learn(total_timesteps=320)
    assert model.num_timesteps >= 320
    env.close()
