"""One-off diagnostic (#13): CommandLayer.act's time with the plan check in two passes
(``OnlineTrajectory.preview_passes``) against one pass of every sample, alternated every 50
steps in one process (both give the same episodes, so both see the same actions and states):
3000 uniform random actions on AnthroPush-v0 (seed 0). Prints mean and median per act.
Usage: python act_passes_ab.py"""

import time

import gymnasium as gym
import numpy as np

import anthro_stack.envs
from anthro_stack.control.trajectory import OnlineTrajectory
from anthro_stack.command import CommandLayer

new = OnlineTrajectory.preview_passes


def one_pass(self, position, step, stride):
    return iter([self.preview(position, step)])


spent = {"new": [], "old": []}
mode = ["new"]
orig_act = CommandLayer.act


def act(self, *a, **k):
    t = time.perf_counter()
    r = orig_act(self, *a, **k)
    spent[mode[0]].append(time.perf_counter() - t)
    return r


CommandLayer.act = act
# (the Python check, whose previews are patched here: since the compiled plan check,
# compiled_plans=False asks for it; older worktrees have no such switch)
import inspect

from anthro_stack.envs.core import AnthroEnv

_python_check = (
    {"compiled_plans": False} if "compiled_plans" in inspect.signature(AnthroEnv).parameters else {}
)
env = gym.make("AnthroPush-v0", **_python_check)
env.reset(seed=0)
env.action_space.seed(0)
for i in range(3000):
    if i % 50 == 0:
        mode[0] = "old" if (i // 50) % 2 else "new"
        OnlineTrajectory.preview_passes = one_pass if mode[0] == "old" else new
    _, _, te, tr, _ = env.step(env.action_space.sample())
    if te or tr:
        env.reset()
for k, v in spent.items():
    print(k, "act mean us", 1e6 * np.mean(v), "median", 1e6 * np.median(v))
