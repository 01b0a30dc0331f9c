"""A peer client: Stable-Baselines3's HerReplayBuffer + DDPG runs on each id (slow)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import anthro_stack.envs  # noqa: F401

sb3 = pytest.importorskip("stable_baselines3")


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ["AnthroPush-v0", "AnthroPickAndPlace-v0"])
def test_sb3_ddpg_her_runs(env_id):
    from stable_baselines3 import DDPG, HerReplayBuffer
    from stable_baselines3.common.noise import NormalActionNoise

    env = gym.make(env_id)
    model = DDPG(
        "MultiInputPolicy",
        env,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future"},
        action_noise=NormalActionNoise(np.zeros(4), 0.2 * np.ones(4)),
        learning_starts=160,
        buffer_size=2000,
        batch_size=32,
        seed=0,
        verbose=0,
    )
    model.learn(total_timesteps=320)
    assert model.num_timesteps >= 320
    env.close()
