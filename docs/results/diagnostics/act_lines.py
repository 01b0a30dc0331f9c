"""One-off diagnostic (#13): line-by-line time of CommandLayer.act, CommandLayer._keep_clear,
solve_ik and the pinocchio backend over 1000 uniform random actions on AnthroPush-v0 (seed 0)
after 50 warm-up steps, in us (line_profiler's own overhead included: compare lines, not
totals). Needs ``pip install line_profiler``.
Usage: python act_lines.py [REPO] (REPO: a worktree whose code to time, default this one)."""

import sys

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym
from line_profiler import LineProfiler

import anthro_stack.envs  # noqa: F401
from anthro_stack.command import CommandLayer
from anthro_stack.control import ik

profiler = LineProfiler(
    CommandLayer.act, CommandLayer._keep_clear, ik.solve_ik, ik._solve_pinocchio
)
env = gym.make("AnthroPush-v0")
env.reset(seed=0)
env.action_space.seed(0)
for _ in range(50):
    env.step(env.action_space.sample())
profiler.enable()
for _ in range(1000):
    _, _, term, trunc, _ = env.step(env.action_space.sample())
    if term or trunc:
        env.reset()
profiler.disable()
profiler.print_stats(output_unit=1e-6)
