"""One-off diagnostic (#13): the wall clock of an env's first steps in a new process [ms] (a
kernel compiled or loaded from numba's cache on the first action shows here as a stall), with
the code of the worktree given as the first argument. Usage: python first_step.py REPO [ENV_ID]"""

import sys

sys.path.insert(0, sys.argv[1])

import time

import gymnasium as gym

import anthro_stack
import anthro_stack.envs  # (registers the ids)

assert anthro_stack.__file__.startswith(sys.argv[1]), anthro_stack.__file__
env = gym.make(sys.argv[2] if len(sys.argv) > 2 else "AnthroPush-v0")
env.reset(seed=0)
env.action_space.seed(0)
times = []
for _ in range(5):
    t = time.perf_counter()
    env.step(env.action_space.sample())
    times.append((time.perf_counter() - t) * 1e3)
print(" ".join(f"{t:.1f}" for t in times))
