"""Training throughput: our DDPG + HER against Stable-Baselines3's DDPG + HerReplayBuffer.

Both on ``AnthroPush-v0``, 3 x 256 networks, batch 256, one gradient step per env step
(``train_freq=1, gradient_steps=1``; ours: 2 episodes then 300 gradient steps, the same ratio),
one torch thread, measured in the same run; ours both with serial collection and with the
next episodes collected in a second process during the updates. Also reports the resident
memory of a replay buffer of 1 M transitions for each (peak RSS growth while allocating and
filling it).

It also prints the arithmetic bound: the multiply-adds of one update, counted from the network
shapes, at the matrix-multiply rate torch reaches on this CPU in the same run. No trainer with
these networks and this batch can update faster than that on one core, whatever else it does.

Run: ``anthro-stack bench train-throughput [--steps 600] [--threads 2]``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np


def ours(
    steps: int,
    collector: str = "serial",
    gradient_steps: int = 300,
    threads: int = 1,
    precision: str = "fp32",
) -> float:
    """Env steps/s of our trainer over ``steps`` env steps, ``gradient_steps`` per 2 episodes
    (300: one per env step). A worker process is started and warmed up before the clock runs
    (its start-up, ~5 s of imports, is paid once per run)."""
    import torch

    from anthro_stack.rl.config import DDPGConfig, LoopConfig, TrainConfig

    torch.set_num_threads(threads)
    episodes = max(2, steps // 150)
    cfg = TrainConfig(
        ddpg=DDPGConfig(precision=precision),
        loop=LoopConfig(
            threads=threads,
            epochs=1,
            episodes_per_epoch=episodes,
            episodes_per_update=2,
            gradient_steps=gradient_steps,
            eval_episodes=0,
            collector=collector,
        ),
    )
    seconds, env_steps = timed_epoch(cfg)
    return env_steps / seconds


def timed_epoch(cfg: Any) -> tuple[float, int]:
    """(wall clock [s], env steps) of one epoch of ``cfg`` on AnthroPush-v0; this process and
    the worker process (if any) run one episode each before the clock runs (numba compiles or
    loads its kernels on their first call, tens of seconds in a fresh checkout)."""
    import tempfile
    from functools import partial

    from anthro_stack.envs import make
    from anthro_stack.rl.collector import EpisodeJob, run_episode
    from anthro_stack.rl.train import Trainer

    with tempfile.TemporaryDirectory() as d:
        tr = Trainer(cfg, partial(make, "AnthroPush-v0"), Path(d), seed=0)
        try:
            warmup = EpisodeJob(0, 0.5, False)
            if tr.collector is not None:
                tr.collector.submit(tr.agent.acting_policy(), [warmup])
            run_episode(tr.env, tr.agent.acting_policy(), warmup, cfg, 0)
            if tr.collector is not None:
                tr.collector.collect()
            t0 = time.perf_counter()
            tr.run_epoch()
            return time.perf_counter() - t0, tr.env_steps
        finally:
            tr.close()


def sb3_ddpg_her(env: gym.Env, **kwargs: Any) -> Any:
    """Stable-Baselines3 DDPG + HerReplayBuffer (future, k = 4) with Gaussian noise 0.2
    (SB3's DDPG has no action noise by default), one gradient step per env step."""
    from stable_baselines3 import DDPG, HerReplayBuffer
    from stable_baselines3.common.noise import NormalActionNoise

    defaults: dict[str, Any] = {"train_freq": 1, "gradient_steps": 1, "seed": 0, "verbose": 0}
    return DDPG(
        "MultiInputPolicy",
        env,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future"},
        action_noise=NormalActionNoise(np.zeros(4), 0.2 * np.ones(4)),
        **{**defaults, **kwargs},
    )


def sb3(steps: int, threads: int = 1) -> float:
    import torch

    torch.set_num_threads(threads)
    model = sb3_ddpg_her(
        gym.make("AnthroPush-v0"),
        learning_starts=150,
        batch_size=256,
        buffer_size=20_000,
        policy_kwargs={"net_arch": [256, 256, 256]},
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    return steps / (time.perf_counter() - t0)


# Resident memory now (VmRSS), not the peak: imports (torch) can peak above a filled buffer.
_RSS = (
    "def rss():\n"
    "    for line in open('/proc/self/status'):\n"
    "        if line.startswith('VmRSS:'):\n"
    "            return int(line.split()[1])\n"
)
MEM_SNIPPET = {
    "ours": (
        _RSS + "import numpy as np\n"
        "from anthro_stack.rl.her import EpisodeBuffer\n"
        "r0 = rss()\n"
        "b = EpisodeBuffer(6667, 150, 27)\n"
        "for x in (b.o, b.ag, b.g, b.a): x.fill(1.0)\n"
        "print((rss() - r0) / 1024)\n"
    ),
    "sb3": (
        _RSS + "import numpy as np, gymnasium as gym, anthro_stack.envs\n"
        "from stable_baselines3.her import HerReplayBuffer\n"
        "env = gym.make('AnthroPush-v0')\n"
        "r0 = rss()\n"
        "b = HerReplayBuffer(1_000_000, env.observation_space, env.action_space, env=None,\n"
        "                    n_envs=1)\n"
        "for d in (b.observations, b.next_observations):\n"
        "    for x in d.values(): x.fill(1.0)\n"
        "b.actions.fill(1.0); b.rewards.fill(1.0)\n"
        "print((rss() - r0) / 1024)\n"
    ),
}


def update_multiply_adds(
    obs: int, goal: int, act: int, hidden: int, layers: int, batch: int
) -> int:
    """Multiply-adds of one DDPG update (critic step, then actor step through the frozen
    critic) with ``layers`` hidden layers of ``hidden`` units, per batch of ``batch``.

    Per sample, with A and C the multiply-adds of one actor and one critic forward pass: target
    actor and target critic (A + C); critic forward and backward (3C: the backward pass costs
    two forwards, for the weight and the input gradients); actor forward (A), critic forward
    (C) and backward to its action input only (C), actor backward (2A). Total 4A + 6C. Biases,
    activations and the optimizer are left out (they are O(weights), not O(batch x weights)).
    """
    inp = obs + goal
    A = inp * hidden + (layers - 1) * hidden * hidden + hidden * act
    C = (inp + act) * hidden + (layers - 1) * hidden * hidden + hidden
    return batch * (4 * A + 6 * C)


def gemm_rate(threads: int = 1, n: int = 256) -> float:
    """Multiply-adds per second of torch's float32 (n x n) @ (n x n) on this CPU."""
    import torch

    torch.set_num_threads(threads)
    a, b = torch.randn(n, n), torch.randn(n, n)
    for _ in range(20):
        a @ b
    reps = 400
    t0 = time.perf_counter()
    for _ in range(reps):
        a @ b
    return reps * n**3 / (time.perf_counter() - t0)


def buffer_memory(which: str) -> float:
    out = subprocess.run(
        [sys.executable, "-c", MEM_SNIPPET[which]], capture_output=True, text=True, check=True
    )
    return float(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="anthro-stack bench train-throughput",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--steps", type=int, default=600, help="env steps per library")
    parser.add_argument(
        "--threads",
        type=int,
        default=1,
        help="also measure ours (2nd process) and SB3 with this many torch threads",
    )
    args = parser.parse_args(argv)
    import anthro_stack.envs  # noqa: F401

    a = ours(args.steps)
    a2 = ours(args.steps, collector="process")
    b = sb3(args.steps)
    print("env steps/s including updates (1 gradient step per env step, 1 torch thread):")
    print(f"  ours, serial collection          {a:6.1f}   {a / b:.2f}x SB3")
    print(f"  ours, episodes in a 2nd process  {a2:6.1f}   {a2 / b:.2f}x SB3 (target >= 4x)")
    print(f"  SB3 DDPG + HerReplayBuffer       {b:6.1f}")
    from anthro_stack.rl.ddpg import cpu_bf16_flags

    flags = cpu_bf16_flags()
    if flags:
        h = ours(args.steps, precision="bf16")
        h2 = ours(args.steps, collector="process", precision="bf16")
        print(
            f"  ours, bf16 autocast (CPU has {', '.join(flags)}): serial {h:.1f} "
            f"({h / b:.2f}x SB3), 2nd process {h2:.1f} ({h2 / b:.2f}x SB3; target >= 3x)"
        )
    else:
        print("  (no bf16 matrix units on this CPU: the bf16 path is not measured; fp32 ran)")
    if args.threads > 1:
        t = args.threads
        at = ours(args.steps, collector="process", threads=t)
        bt = sb3(args.steps, threads=t)
        print(
            f"with {t} torch threads: ours (2nd process) {at:.1f}, SB3 {bt:.1f} -> {at / bt:.2f}x"
        )
    macs = update_multiply_adds(27, 3, 4, 256, 3, 256)
    rate = gemm_rate()
    bound = rate / macs
    print(
        f"arithmetic bound, 1 thread: one update = {2 * macs / 1e9:.2f} GFLOP; torch's 256^3 "
        f"matmul runs at {2 * rate / 1e9:.1f} GFLOP/s here -> at most {bound:.0f} updates/s, "
        f"i.e. {bound / b:.2f}x SB3's measured rate even with free env steps (4x needs "
        f"{4 * b:.0f})"
    )
    c = ours(args.steps, gradient_steps=40)
    c2 = ours(args.steps, collector="process", gradient_steps=40)
    print("at the paper's ratio (40 gradient steps per 2 episodes), ours:")
    print(f"  serial {c:.1f}, episodes in a 2nd process {c2:.1f} env steps/s -> {c2 / c:.2f}x")
    m_ours, m_sb3 = buffer_memory("ours"), buffer_memory("sb3")
    print(
        f"replay buffer of 1 M transitions, resident memory: ours {m_ours:.0f} MB, "
        f"SB3 {m_sb3:.0f} MB (target <= 1024 MB)"
    )
    return 0
