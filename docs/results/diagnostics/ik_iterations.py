"""One-off diagnostic (#13): how hard the command layer's IK works on random actions: DLS
iterations per solve (mean, median, 90th percentile, max), the share of converged solves and
the time per solve_ik call (mean, median), over 1000 uniform random AnthroPush-v0 actions
(seed 0). Usage: python ik_iterations.py [REPO]."""

import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym
import numpy as np

import anthro_stack.command as command
import anthro_stack.envs  # noqa: F401

solves: list[tuple[int, bool, float]] = []
solve_ik = command.solve_ik


def timed(*a, **k):
    t = time.perf_counter()
    result = solve_ik(*a, **k)
    solves.append((result.iterations, result.converged, time.perf_counter() - t))
    return result


command.solve_ik = timed
env = gym.make("AnthroPush-v0")
env.reset(seed=0)
env.action_space.seed(0)
for _ in range(1000):
    _, _, term, trunc, _ = env.step(env.action_space.sample())
    if term or trunc:
        env.reset()
it = np.array([s[0] for s in solves])
us = np.array([s[2] for s in solves]) * 1e6
print(
    f"{len(solves)} solves: iterations mean {it.mean():.1f}, median {np.median(it):.0f}, "
    f"p90 {np.percentile(it, 90):.0f}, max {it.max()}; converged "
    f"{np.mean([s[1] for s in solves]):.1%}; us a solve mean {us.mean():.1f}, "
    f"median {np.median(us):.1f}"
)
