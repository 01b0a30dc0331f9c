"""One-off diagnostic (#16): when the CAN deployment faults on "every motor silent", which side
stalled? Times the host's writes (``CanTarget.write``) and the mock rig's physics steps
(``MockRig._step_scene``) over ``deploy.run_can`` episodes under ``realistic``. Between two
episodes both pause for the next episode's set-up (~70 ms here), so with N episodes the N - 1
largest gaps are those. Usage: python can_stall.py TASK POLICY EPISODES"""
import sys
import time

import numpy as np

from anthro_stack import deploy
from anthro_stack.hil import rig as R
from anthro_stack.targets.can import target as CT

rig_t: list[float] = []
host_t: list[float] = []
step_scene, write = R.MockRig._step_scene, CT.CanTarget.write


def timed_step(self, now):
    rig_t.append(time.perf_counter())
    return step_scene(self, now)


def timed_write(self, c):
    host_t.append(time.perf_counter())
    return write(self, c)


R.MockRig._step_scene = timed_step
CT.CanTarget.write = timed_write
task, policy, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
r = deploy.run_can(task, policy, n, 7100000, capture=deploy.Capture(progress=False), randomization="realistic")
for name, t in (("rig steps", rig_t), ("host writes", host_t)):
    g = np.diff(np.array(t)) * 1e3
    within = np.sort(g)[: g.size - (n - 1)]  # without the N - 1 set-up pauses
    print(f"{name}: median gap {np.median(g):.2f} ms, p99.9 {np.percentile(g, 99.9):.2f} ms, "
          f"largest within episodes {np.round(within[-4:], 1)} ms, the {n - 1} largest "
          f"{np.round(np.sort(g)[g.size - (n - 1):], 1)} ms")  # fmt: skip
print("faults:", r.faults)
