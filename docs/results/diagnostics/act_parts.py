"""One-off diagnostic (#13): where CommandLayer.act's time goes, in us per action: act, its
clearance step (_keep_clear) and, inside, the IK, Clearance.start, Clearance.violation,
Clearance.path_args and the compiled plan check (path_check.pull_back); where the code has the
one compiled call (control/action_target.py), that call and the Python around it instead
(act's other parts then print 0). Each timed with perf_counter around its call over 2000
uniform random AnthroPush-v0 actions (seed 0) after 50 warm-up steps, and the joint reads
(act's and the observation's). Usage: python act_parts.py [REPO]."""

import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym

import anthro_stack.command as command
import anthro_stack.envs  # noqa: F401
from anthro_stack.control.clearance import Clearance

spent: dict[str, float] = {}


class Timed:
    """``f`` with its time added to ``spent[key]``; other attributes are ``f``'s (numba's
    ``signatures``, which the command layer reads)."""

    def __init__(self, f, key):
        self.f, self.key = f, key

    def __call__(self, *a, **k):
        t = time.perf_counter()
        out = self.f(*a, **k)
        spent[self.key] = spent.get(self.key, 0.0) + time.perf_counter() - t
        return out

    def __getattr__(self, name):
        return getattr(self.f, name)

    def __get__(self, obj, cls=None):  # (as a method: bound to the instance)
        return self if obj is None else (lambda *a, **k: self(obj, *a, **k))


def timed(owner, name, key):
    setattr(owner, name, Timed(getattr(owner, name), key))


timed(command.CommandLayer, "act", "act")
timed(command.CommandLayer, "_keep_clear", "  clearance step")
timed(command, "solve_ik", "  IK")
timed(command, "pull_back", "    plan check (pull_back)")
timed(Clearance, "start", "    Clearance.start")
timed(Clearance, "violation", "    Clearance.violation")
timed(Clearance, "path_args", "    Clearance.path_args")
if hasattr(command, "action_target"):
    timed(command, "action_target", "  action_target (one compiled call)")
from anthro_stack.targets.pybullet import PyBulletTarget

timed(PyBulletTarget, "read_state", "read_state (act's and the observation's)")
env = gym.make("AnthroPush-v0")
env.reset(seed=0)
env.action_space.seed(0)
for _ in range(50):
    env.step(env.action_space.sample())
spent.clear()
N = 2000
for _ in range(N):
    _, _, term, trunc, _ = env.step(env.action_space.sample())
    if term or trunc:
        env.reset()
for key in ("act", "  action_target (one compiled call)", "  IK", "  clearance step",
            "    Clearance.start", "    Clearance.violation", "    Clearance.path_args",
            "    plan check (pull_back)", "read_state (act's and the observation's)"):  # fmt: skip
    print(f"{key:40s} {spent.get(key, 0.0) / N * 1e6:7.1f} us/action")
