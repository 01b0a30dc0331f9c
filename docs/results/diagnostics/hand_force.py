"""One-off diagnostic (#12/#16 hand): the contact audit with the hand's drive force raised
(a stand-in for a self-locking leadscrew's holding force). Usage: force envs streams
Run on a checkout of fb99fe6 (it patches that code's Scene.effort / _effort_list)."""
import sys
import numpy as np
from anthro_stack.sim import scene as scene_mod
from anthro_stack.bench import contact_audit as ca

force = float(sys.argv[1])
orig = scene_mod.Scene.__init__
def patched(self, *a, **k):
    orig(self, *a, **k)
    self.effort = self.effort.copy(); self.effort[self.joint_index[scene_mod.HAND_JOINT] if False else -1] = force
    self._effort_list = self.effort.tolist()
scene_mod.Scene.__init__ = patched
orig_rb = scene_mod.Scene.rebuild
def patched_rb(self, *a, **k):
    orig_rb(self, *a, **k)
    self.effort = self.effort.copy(); self.effort[-1] = force; self._effort_list = self.effort.tolist()
scene_mod.Scene.rebuild = patched_rb
res = ca.run_audit(tuple(sys.argv[2].split(",")), int(sys.argv[3]), progress=False)
hand = [r for r in res]
print(ca.format_results(res))
