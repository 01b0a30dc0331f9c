"""One-off diagnostic (#13): what numba's dispatch of one argument costs from Python, in µs a
call of a compiled function that returns 0 (best of 3 runs of 20 000 calls): an array, a float,
the command layer's 17 constants for action_target as a tuple and as one Bundle, the target's
stream data as a NamedTuple of NamedTuples and as the Bundle of it that PyBulletTarget.stream
returns (from 2026-12-22's session on), and the env's observation reader (a Bundle).
Usage: python dispatch_cost.py"""

import time

import gymnasium as gym
import numpy as np
from numba import njit

import anthro_stack.envs  # noqa: F401

env = gym.make("AnthroPush-v0", disable_env_checker=True)
env.reset(seed=0)
env.step(np.zeros(4))
u = env.unwrapped
model = u.layer._action_model


@njit
def zero(x):  # type: ignore[no-untyped-def]
    return 0


def best(x, n=20000):
    zero(x)
    runs = []
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            zero(x)
        runs.append((time.perf_counter() - t0) / n * 1e6)
    return min(runs)


for name, x in (
    ("an array (8,)", np.zeros(8)),
    ("a float", 0.5),
    ("action_target's constants, a tuple", model.values),
    ("action_target's constants, a Bundle", model),
    ("the target's stream data, a NamedTuple", u.target.stream().values),
    ("the target's stream data, a Bundle", u.target.stream()),
    ("the env's observation reader (Bundle)", u._reader()),
):
    print(f"{name:42s} {best(x):6.2f} us")
env.close()
