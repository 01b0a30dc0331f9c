"""Epoch wall clock: one paper-faithful epoch of ours against Stable-Baselines3, in one run.

One epoch as the paper defines it: 100 training episodes with an update of 40 gradient steps
after every 2 episodes, then 50 deterministic evaluation episodes, on ``AnthroPush-v0``,
3 x 256 networks, batch 256, one torch thread per process. Ours runs the
``push_paper_no_expert`` preset (no dataset needed) serially and with the process collector,
with one worker process (the second core collects the next episodes during the updates) and
with two (both cores step episodes while this process updates; the same run); SB3 runs DDPG +
HerReplayBuffer at the same ratio (``train_freq=(2, "episode")``, ``gradient_steps=40``) and
its own deterministic rollouts for the evaluation. Printed: seconds per epoch and the ratios.

Run: ``anthro-stack bench epoch``.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import gymnasium as gym
import numpy as np


def ours(collector: str, workers: int = 1) -> float:
    """Wall clock [s] of one epoch of ``push_paper_no_expert`` with ``workers`` episode
    workers for the process collector (they are started and warmed up before the clock
    runs)."""
    import torch

    from anthro_stack.bench.train_throughput import timed_epoch
    from anthro_stack.paths import data_dir
    from anthro_stack.rl.config import load_train_config

    torch.set_num_threads(1)
    cfg = load_train_config(data_dir("controllers") / "training" / "push_paper_no_expert.toml")
    loop = dataclasses.replace(cfg.loop, collector=collector, workers=workers)
    cfg = dataclasses.replace(cfg, loop=loop)
    return timed_epoch(cfg)[0]


def sb3() -> float:
    """Wall clock [s] of the same epoch for SB3 DDPG + HerReplayBuffer."""
    import torch

    from anthro_stack.bench.train_throughput import sb3_ddpg_her

    torch.set_num_threads(1)
    env = gym.make("AnthroPush-v0")
    model = sb3_ddpg_her(
        env,
        train_freq=(2, "episode"),
        gradient_steps=40,
        learning_starts=0,
        batch_size=256,
        buffer_size=1_000_000,
        policy_kwargs={"net_arch": [256, 256, 256]},
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=100 * 150)
    for i in range(50):  # the evaluation: deterministic rollouts
        obs, _ = env.reset(seed=1_000_000 + i)
        done = False
        while not done:
            a, _ = model.predict(obs, deterministic=True)
            obs, _, term, trunc, _ = env.step(np.asarray(a))
            done = term or trunc
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="anthro-stack bench epoch", description=__doc__)
    parser.parse_args(argv)
    import anthro_stack  # noqa: F401  (registers the env ids)

    serial, process, two = ours("serial"), ours("process"), ours("process", workers=2)
    theirs = sb3()
    print("one paper-faithful epoch (100 training + 50 evaluation episodes, 40 gradient steps")
    print("per 2 episodes) on AnthroPush-v0, 1 torch thread per process:")
    print(f"  ours, serial                     {serial:6.1f} s   {theirs / serial:.2f}x SB3")
    print(f"  ours, episodes in a 2nd process  {process:6.1f} s   {theirs / process:.2f}x SB3 "
          "(targets with both cores: >= 1.5x SB3, <= 40 s)")  # fmt: skip
    print(f"  ours, episodes in 2 workers      {two:6.1f} s   {theirs / two:.2f}x SB3 "
          "(3 processes on this machine's cores)")  # fmt: skip
    print(f"  SB3 DDPG + HerReplayBuffer       {theirs:6.1f} s")
    return 0
