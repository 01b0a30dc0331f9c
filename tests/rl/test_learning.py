"""DDPG + HER learns a small sparse-reward goal task; train/resume round trip (slow)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from anthro_stack.rl.config import DDPGConfig, HERConfig, LoopConfig, TrainConfig
from anthro_stack.rl.train import CheckpointError, load_checkpoint, train


class PointReach(gym.Env):
    """A 2-D point moved by its action (0.1 per step) to a goal; sparse reward, 20 steps."""

    def __init__(self) -> None:
        box = gym.spaces.Box
        self.observation_space = gym.spaces.Dict(
            {
                "observation": box(-2, 2, (2,), np.float64),
                "achieved_goal": box(-2, 2, (2,), np.float64),
                "desired_goal": box(-2, 2, (2,), np.float64),
            }
        )
        self.action_space = box(-1, 1, (2,), np.float32)
        self.p = np.zeros(2)
        self.g = np.zeros(2)

    def compute_reward(self, ag, g, info):  # type: ignore[no-untyped-def]
        return -(np.linalg.norm(ag - g, axis=-1) > 0.1).astype(np.float32)

    def _obs(self):  # type: ignore[no-untyped-def]
        return {
            "observation": self.p.copy(),
            "achieved_goal": self.p.copy(),
            "desired_goal": self.g.copy(),
        }

    def reset(self, *, seed=None, options=None):  # type: ignore[no-untyped-def]
        super().reset(seed=seed)
        self.p = self.np_random.uniform(-1, 1, 2)
        self.g = np.clip(self.p + self.np_random.uniform(-0.8, 0.8, 2), -1, 1)
        return self._obs(), {}

    def step(self, a):  # type: ignore[no-untyped-def]
        self.p = np.clip(self.p + 0.1 * np.clip(a, -1, 1), -2, 2)
        ok = bool(np.linalg.norm(self.p - self.g) <= 0.1)
        return self._obs(), float(ok) - 1.0, False, False, {"is_success": ok}


gym.register("TestPointReach-v0", entry_point=PointReach, max_episode_steps=20)

TINY = TrainConfig(
    ddpg=DDPGConfig(hidden=64, layers=2, batch_size=128),
    her=HERConfig(k=4, buffer_episodes=2000),
    loop=LoopConfig(
        epochs=12, episodes_per_epoch=20, episodes_per_update=2, gradient_steps=20, eval_episodes=20
    ),
)


@pytest.mark.slow
def test_ddpg_her_solves_point_reach(tmp_path: Path):
    rows = train(
        TINY, lambda: gym.make("TestPointReach-v0"), tmp_path / "run", seed=0, progress=False
    )
    assert max(r["success_rate"] for r in rows) >= 0.8, [r["success_rate"] for r in rows]


@pytest.mark.slow
def test_resume_continues_exactly(tmp_path: Path):
    cfg = dataclasses.replace(TINY, loop=dataclasses.replace(TINY.loop, epochs=2))
    make = lambda: gym.make("TestPointReach-v0")  # noqa: E731
    full = train(cfg, make, tmp_path / "full", seed=3, progress=False)
    one = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, epochs=1))
    train(one, make, tmp_path / "part", seed=3, progress=False)
    # resume the 1-epoch run to 2 epochs: same config as `full` from here on
    import json

    cfg_path = tmp_path / "part" / "checkpoint.pt"
    state = load_checkpoint(cfg_path)
    assert json.loads(state["config"])["loop"]["epochs"] == 1
    resumed = train_resume(cfg, make, tmp_path / "part")
    for k in ("success_rate", "critic_loss", "q_mean", "env_steps"):
        assert resumed[0][k] == full[1][k], k


def train_resume(cfg, make, out):  # type: ignore[no-untyped-def]
    """Resume with a larger epoch budget (the only allowed difference)."""
    import json

    import torch

    ckpt = out / "checkpoint.pt"
    state = load_checkpoint(ckpt)
    state["config"] = json.dumps(cfg.to_dict())
    torch.save(state, ckpt)
    return train(cfg, make, out, seed=3, resume=True, progress=False)


def test_corrupt_or_foreign_checkpoint_is_refused(tmp_path: Path):
    bad = tmp_path / "checkpoint.pt"
    bad.write_bytes(b"garbage")
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_checkpoint(bad)
    import torch

    torch.save({"hello": 1}, bad)
    with pytest.raises(CheckpointError, match="not an anthro_stack"):
        load_checkpoint(bad)
    with pytest.raises(CheckpointError, match="no checkpoint"):
        load_checkpoint(tmp_path / "missing.pt")
