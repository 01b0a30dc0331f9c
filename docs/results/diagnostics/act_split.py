"""One-off diagnostic (#13): where CommandLayer.act's time goes per action (IK, keepout, violation/project,
preview, path_clear, the ticks), 600 uniform random actions on AnthroPush-v0 after a warm-up.
Usage: python act_split.py [REPO] (REPO: a worktree whose code to time, default this one)."""
import sys, time
if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])
import gymnasium as gym, numpy as np
import anthro_stack.envs  # noqa
from anthro_stack import command as cmdmod
from anthro_stack.command import CommandLayer
from anthro_stack.control.clearance import Clearance
from anthro_stack.control.trajectory import OnlineTrajectory
spent, calls = {}, {}
def timed(owner, name, key):
    f = getattr(owner, name)
    def w(*a, **k):
        t = time.perf_counter(); r = f(*a, **k)
        spent[key] = spent.get(key, 0.0) + time.perf_counter() - t
        calls[key] = calls.get(key, 0) + 1
        return r
    setattr(owner, name, w)
timed(CommandLayer, "act", "act")
timed(cmdmod, "solve_ik", " solve_ik")
timed(CommandLayer, "_keep_clear", " _keep_clear")
timed(Clearance, "keepout", "  keepout")
timed(Clearance, "min_height", "  min_height")
timed(Clearance, "violation", "  violation")
timed(Clearance, "project", "  project")
timed(OnlineTrajectory, "preview", "  preview")
timed(Clearance, "path_clear", "  path_clear")
timed(CommandLayer, "tick", "tick")
env = gym.make("AnthroPush-v0")
rng = np.random.default_rng(0)
env.reset(seed=0)
for i in range(60):
    env.step(rng.uniform(-1, 1, 4))
spent.clear(); calls.clear()
n = 0
t0 = time.perf_counter()
for ep in range(6):
    env.reset(seed=ep + 1)
    for i in range(100):
        env.step(rng.uniform(-1, 1, 4)); n += 1
total = time.perf_counter() - t0
print(f"{n} env steps, {total/n*1e6:.0f} us per env step")
for k, v in spent.items():
    print(f"{k:16s} {v/n*1e6:8.1f} us/step  calls/step {calls[k]/n:6.2f}  {v/calls[k]*1e6:7.1f} us/call")
