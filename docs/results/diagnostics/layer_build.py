"""One-off diagnostic (#13): what an env reset costs: CommandLayer construction (one a reset),
Scene.rebuild and the whole reset, medians of 200 in us / ms, on AnthroPush-v0.
Usage: python layer_build.py [REPO]."""

import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym
import numpy as np

import anthro_stack.envs  # noqa: F401
from anthro_stack.command import CommandLayer


def median_s(f, n=200):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return float(np.median(out))


env = gym.make("AnthroPush-v0")
env.reset(seed=0)
u = env.unwrapped
layer = median_s(
    lambda: CommandLayer(
        u.target, u.config, kin=u.kin, clip_limit=0.05, action_mode=u.action_mode,
        gripper_blocked=True,
    )
)  # fmt: skip
rebuild, reset = median_s(u.scene.rebuild), median_s(env.reset)
print(f"CommandLayer {layer * 1e6:.0f} us, Scene.rebuild {rebuild * 1e3:.2f} ms, "
      f"reset {reset * 1e3:.2f} ms")  # fmt: skip
