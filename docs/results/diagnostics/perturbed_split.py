"""One-off diagnostic (#13, the randomization's cost): where a step of AnthroPush-v0 goes,
nominal, under `realistic` with the position motors and under `realistic` as it is (the MIT
law), alternated twice: 1500 uniform random steps (seed 0, after 50 warm-up steps, a reset every
150), env.step's wall clock and, timed from Python around their calls, the reset, the
observation, the action (`CommandLayer.act`), the guard's compiled streams (`SafetyGuard.stream`,
the target's after-tick hooks included), those hooks (`PyBulletTarget.after_stream`) and the
ticks in Python (`CommandLayer.tick`; the MIT law's substeps inside them), in µs a step; and
the share of ticks the compiled stream wrote. Usage: python perturbed_split.py [REPO]"""

import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym
import numpy as np

import anthro_stack.command as command
import anthro_stack.envs  # noqa: F401
import anthro_stack.envs.core as core
import anthro_stack.safety.guard as guard
from anthro_stack.randomization import load_profile
from anthro_stack.targets.pybullet import PyBulletTarget

spent: dict[str, float] = {}


def wrap(cls, name):
    f = getattr(cls, name, None)
    if f is None:
        return

    def timed(*a, **k):
        t = time.perf_counter()
        r = f(*a, **k)
        spent[name] = spent.get(name, 0.0) + time.perf_counter() - t
        return r

    setattr(cls, name, timed)


for cls, name in (
    (core.AnthroEnv, "reset"), (core.AnthroEnv, "_observation"), (command.CommandLayer, "act"),
    (guard.SafetyGuard, "stream"), (PyBulletTarget, "after_stream"), (command.CommandLayer, "tick"),
):  # fmt: skip
    wrap(cls, name)
realistic = load_profile("realistic")
profiles = {"nominal": None, "realistic, position motors": realistic.with_factor(
    "motor.model", "position"), "realistic": realistic}  # fmt: skip
n = 1500
for _ in range(2):
    for label, profile in profiles.items():
        env = gym.make("AnthroPush-v0", disable_env_checker=True, randomization=profile)
        env.reset(seed=0)
        actions = np.random.default_rng(0).uniform(-1, 1, (n + 50, 4))
        for a in actions[:50]:
            env.step(a)
        spent.clear()
        streamed = ticks = 0
        t0 = time.perf_counter()
        for i, a in enumerate(actions[50:]):
            env.step(a)
            if i % 150 == 149:
                c = env.unwrapped.layer.guard.counters
                streamed, ticks = streamed + c.streamed_ticks, ticks + c.ticks
                env.reset()
        total = time.perf_counter() - t0
        parts = "  ".join(f"{k} {1e6 * v / n:.1f}" for k, v in spent.items())
        print(f"{label:28s} step {1e6 * total / n:7.1f} us: {parts}; "
              f"streamed {streamed}/{ticks} ticks")  # fmt: skip
        env.close()
