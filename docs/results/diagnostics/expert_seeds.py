"""One-off diagnostic (#12 hand): the Pick-and-Place expert on given seeds at a hand force cap F.
Run on a checkout of 7dc5879 (it patches that code's Scene.motor_force, the symmetric cap)."""
import sys
from anthro_stack.sim import scene as scene_mod
from anthro_stack import deploy
F = float(sys.argv[1]); seeds = [int(x) for x in sys.argv[2].split(",")]
def fix(self):
    self.motor_force = self.motor_force.copy(); self.motor_force[-1] = F; self._motor_force_list = self.motor_force.tolist()
for name in ("__init__", "rebuild"):
    orig = getattr(scene_mod.Scene, name)
    def wrap(self, *a, _orig=orig, **k):
        _orig(self, *a, **k); fix(self)
    setattr(scene_mod.Scene, name, wrap)
agent = deploy.make_policy("pick_and_place", "expert")
fails = [s for s in seeds if not deploy.run("pick_and_place", agent, 1, s, capture=deploy.Capture(progress=False)).successes[0]]
print(f"F={F}: {len(fails)} failures of {len(seeds)}: {fails}")
