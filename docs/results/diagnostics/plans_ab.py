"""One-off diagnostic (#13): the compiled Ruckig and plan check against Ruckig's binding and
the check in Python, in one process: two AnthroPush-v0 envs (``compiled_plans`` True and
False; the same episodes bit for bit), 8 rounds of 300 uniform random actions each, the order
alternated every round; prints the median us per env step of each and the median ratio.
Usage: python plans_ab.py [REPO] (REPO: a worktree whose code to time, default this one)."""

import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym
import numpy as np

import anthro_stack.envs  # noqa: F401


def run(env, n):
    t = time.perf_counter()
    for _ in range(n):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    return (time.perf_counter() - t) / n * 1e6


envs = {k: gym.make("AnthroPush-v0", compiled_plans=k) for k in (True, False)}
for env in envs.values():
    env.reset(seed=0)
    env.action_space.seed(0)
    run(env, 50)
spent = {True: [], False: []}
for r in range(8):
    for k in (True, False) if r % 2 else (False, True):
        spent[k].append(run(envs[k], 300))
ratio = np.median(np.array(spent[False]) / np.array(spent[True]))
print(
    f"us per env step: compiled {np.median(spent[True]):.0f}, binding {np.median(spent[False]):.0f}"
    f" ({ratio:.2f}x)"
)
