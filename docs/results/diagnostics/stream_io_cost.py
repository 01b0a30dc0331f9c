"""One-off diagnostic (#13): the target's compiled joint read and clock read in a compiled loop
of 20 000, through what PyBulletTarget.stream returns at REPO's commit (a NamedTuple before
5c04d33, a Bundle of it from there on), best of 5 runs [µs a read], at one state of
AnthroPush-v0 (after 3 zero actions). Usage: python stream_io_cost.py REPO"""

import sys
import time

sys.path.insert(0, sys.argv[1])

import gymnasium as gym
import numpy as np
from numba import njit

import anthro_stack.envs  # noqa: F401
from anthro_stack.targets.base import stream_now, stream_read

env = gym.make("AnthroPush-v0", disable_env_checker=True)
env.reset(seed=0)
for _ in range(3):
    env.step(np.zeros(4))
data = env.unwrapped.target.stream()


@njit
def reads(d, n):  # type: ignore[no-untyped-def]
    q, qd, s = np.empty(8), np.empty(8), 0.0
    for _ in range(n):
        stream_read(d, q, qd)
        s += stream_now(d)
    return s


reads(data, 1)
best = 1e9
for _ in range(5):
    t = time.perf_counter()
    reads(data, 20000)
    best = min(best, (time.perf_counter() - t) / 20000 * 1e6)
print(f"{type(data).__name__}: read + clock {best:.3f} us")
