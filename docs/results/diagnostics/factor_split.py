"""One-off diagnostic (#13, the randomization's cost): what each group of `realistic`'s factors
costs an AnthroPush-v0 step, with the position motors: the step time nominal, under the whole
profile, and under the profile with one section's factors (encoder, object = the camera,
command = latency and jitter, dynamics) left out, 1200 uniform random steps (seed 0, after 50
warm-up steps, a reset every 150), the faster of two alternated rounds, µs a step.
Usage: python factor_split.py [REPO]"""

import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym
import numpy as np

import anthro_stack.envs  # noqa: F401
from anthro_stack.randomization import Profile, load_profile

whole = load_profile("realistic").with_factor("motor.model", "position")
profiles: dict[str, Profile | None] = {"nominal": None, "realistic, position motors": whole}
for section in ("encoder", "object", "command", "dynamics"):
    kept = {k: v for k, v in whole.factors.items() if not k.startswith(section + "_")}
    profiles[f"  without {section}"] = Profile(f"without {section}", kept, "")
n = 1200
best: dict[str, float] = {}
for _ in range(2):
    for label, profile in profiles.items():
        env = gym.make("AnthroPush-v0", disable_env_checker=True, randomization=profile)
        env.reset(seed=0)
        actions = np.random.default_rng(0).uniform(-1, 1, (n + 50, 4))
        for a in actions[:50]:
            env.step(a)
        t0 = time.perf_counter()
        for i, a in enumerate(actions[50:]):
            env.step(a)
            if i % 150 == 149:
                env.reset()
        us = 1e6 * (time.perf_counter() - t0) / n
        best[label] = min(best.get(label, us), us)
        env.close()
for label, us in best.items():
    print(f"{label:28s} {us:7.1f} us a step")
