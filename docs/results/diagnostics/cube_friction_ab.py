"""One-off diagnostic (#13): AnthroPush-v0 env steps/s with the cube's spinning and rolling
friction at the SceneConfig defaults and at SPIN / ROLL (changeDynamics right after every
cube is made), alternated pairs of 1500 uniform random steps (seed 0, 50 warm-up steps).
Usage: python cube_friction_ab.py [SPIN ROLL [PAIRS]] (default 0.001 0.0001 4)."""

import sys

import numpy as np

import anthro_stack.envs  # noqa: F401
from anthro_stack.bench.env_throughput import measure_env
from anthro_stack.sim import SceneConfig
from anthro_stack.sim import scene as scene_module

spin, roll = (float(a) for a in sys.argv[1:3]) if len(sys.argv) > 2 else (0.001, 0.0001)
pairs = int(sys.argv[3]) if len(sys.argv) > 3 else 4
add_cube = scene_module.Scene._add_cube


def with_friction(self):
    add_cube(self)
    self.client.changeDynamics(self.cube, -1, spinningFriction=spin, rollingFriction=roll)


def rate(patched: bool) -> float:
    scene_module.Scene._add_cube = with_friction if patched else add_cube
    return measure_env("AnthroPush-v0", 1500)


d = SceneConfig()
print(f"defaults: spinning {d.cube_spinning_friction}, rolling {d.cube_rolling_friction}; "
      f"against spinning {spin}, rolling {roll}")  # fmt: skip
ratios = []
for _ in range(pairs):
    a, b = rate(False), rate(True)
    ratios.append(a / b)
    print(f"defaults {a:.0f}  against {b:.0f} env steps/s  ratio {a / b:.3f}", flush=True)
print(f"defaults / against: median {np.median(ratios):.3f} ({min(ratios):.3f}-{max(ratios):.3f})")
