"""One-off diagnostic (#13): the command layer's own cost per control tick (Ruckig's sample,
the guard, the layer), without physics: a kinematic echo target that reports what was last
written. 400 uniform random push actions (seed 0) x 20 ticks, best of 5 runs; ``act`` timed
apart. Usage: python layer_tick_echo.py [REPO] (REPO: a worktree whose code to time)."""
import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import numpy as np

from anthro_stack.command import CommandLayer, start_pose
from anthro_stack.config import load_controller_config
from anthro_stack.targets.base import Target
from anthro_stack.types import JointState


class Echo(Target):
    dt = 1 / 240

    def __init__(self, q):
        self.q, self.v, self.t = q, np.zeros(8), 0.0

    def enable(self):
        pass

    def disable(self):
        pass

    def read_state(self):
        return JointState(self.q, self.v, self.t)

    def write(self, c):
        self.q, self.v, self.t = c.position, c.velocity, self.t + self.dt

    def now(self):
        return self.t


cfg = load_controller_config()
layer = CommandLayer(
    Echo(start_pose(cfg, True)), cfg, action_mode="scale", clip_limit=0.05, gripper_blocked=True
)
layer.start()
actions = np.random.default_rng(0).uniform(-1, 1, (450, 4))
for a in actions[:50]:
    layer.step(a)
ticks, acts = [], []
for _ in range(5):
    t, ta = time.perf_counter(), 0.0
    for a in actions[50:]:
        t0 = time.perf_counter()
        layer.act(a)
        ta += time.perf_counter() - t0
        for _ in range(20):
            layer.tick()
    ticks.append((time.perf_counter() - t - ta) / 8000 * 1e6)
    acts.append(ta / 400 * 1e6)
print(f"tick {min(ticks):.2f} us (runs: {[round(x, 1) for x in ticks]}), act {min(acts):.0f} us")
