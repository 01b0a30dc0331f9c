"""One-off diagnostic (#13): where an AnthroPush-v0 step's time goes, per physics sub-step.
1000 uniform random actions (seed 0), a reset every 50 steps; each part timed with
perf_counter around its call (nested: ``tick`` holds the target's ``read_state`` and ``write``,
``write`` holds the ``physics`` and ``set_targets``; where the code has the guard's compiled
stream, ``stream`` holds the ``samples``, the compiled ``guard.stream`` and the ``advance``).
Usage: python env_step_split.py [REPO] (REPO: a worktree whose code to time, default this
one)."""

import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym
import numpy as np

import anthro_stack.envs  # noqa: F401
from anthro_stack.command import CommandLayer
from anthro_stack.envs.core import AnthroEnv
from anthro_stack.sim.scene import Scene
from anthro_stack.targets.pybullet import PyBulletTarget

spent: dict[str, float] = {}


def timed(owner, name, key):
    f = getattr(owner, name)

    def wrapper(*a, **k):
        t = time.perf_counter()
        r = f(*a, **k)
        spent[key] = spent.get(key, 0.0) + time.perf_counter() - t
        return r

    setattr(owner, name, wrapper)


for owner, name, key in (
    (CommandLayer, "act", "act (clip, envelope, IK, clearance)"),
    (CommandLayer, "tick", "tick (Ruckig, guard, target)"),
    (PyBulletTarget, "read_state", "  read_state"),
    (PyBulletTarget, "write", "  write"),
    (Scene, "step", "    physics (stepSimulation)"),
    (Scene, "set_position_targets", "    set_position_targets"),
    (AnthroEnv, "_observation", "observation"),
):
    timed(owner, name, key)
if hasattr(CommandLayer, "_stream_ticks"):  # the compiled stream of plain ticks (7342b51)
    from anthro_stack.control.trajectory import OnlineTrajectory
    from anthro_stack.safety.guard import SafetyGuard

    for owner, name, key in (
        (CommandLayer, "_stream_ticks", "stream (plain ticks, compiled)"),
        (OnlineTrajectory, "samples", "  samples (Ruckig at_time)"),
        (SafetyGuard, "stream", "  guard.stream (C API I/O, physics, guard)"),
        (OnlineTrajectory, "advance", "  advance (Ruckig update)"),
    ):
        timed(owner, name, key)
env = gym.make("AnthroPush-v0", disable_env_checker=True)
env.reset(seed=0)
actions = np.random.default_rng(0).uniform(-1, 1, (1100, 4))
for a in actions[:100]:
    env.step(a)
spent.clear()
t0 = time.perf_counter()
for i, a in enumerate(actions[100:]):
    env.step(a)
    if i % 50 == 49:
        t = time.perf_counter()
        env.reset()
        spent["reset"] = spent.get("reset", 0.0) + time.perf_counter() - t
total = time.perf_counter() - t0
sub = 1000 * 20
print(f"total {1e6 * total / sub:.1f} us per sub-step ({1000 / total:.0f} env steps/s)")
order = [
    "act (clip, envelope, IK, clearance)", "tick (Ruckig, guard, target)", "  read_state",
    "  write", "    set_position_targets", "    physics (stepSimulation)",
    "stream (plain ticks, compiled)", "  samples (Ruckig at_time)",
    "  guard.stream (C API I/O, physics, guard)", "  advance (Ruckig update)", "observation",
    "reset",
]  # fmt: skip
for k in order:
    print(f"  {k:40s} {1e6 * spent.get(k, 0.0) / sub:6.1f} us")
