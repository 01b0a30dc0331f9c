"""One-off diagnostic (#13): a new process's start with the code of REPO: the import, gym.make
plus the first reset of AnthroPush-v0 (numba loads, or compiles, the env's kernels there) and a
second reset [s, s, ms]. Usage: python first_reset.py REPO"""

import sys
import time

sys.path.insert(0, sys.argv[1])
t0 = time.perf_counter()
import gymnasium as gym  # noqa: E402

import anthro_stack.envs  # noqa: E402, F401

t1 = time.perf_counter()
env = gym.make("AnthroPush-v0")
env.reset(seed=0)
t2 = time.perf_counter()
env.reset(seed=1)
t3 = time.perf_counter()
print(
    f"import {t1 - t0:.2f} s, make + first reset {t2 - t1:.2f} s, "
    f"second reset {1e3 * (t3 - t2):.1f} ms"
)
