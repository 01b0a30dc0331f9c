"""Where an env step of AnthroPush-v0 spends its time: timers around the command layer's act and tick,
the guard's tick, the target's read and write, the physics step and Ruckig's update, over 140
random-action steps of one episode. Run: python docs/results/diagnostics/step_parts.py"""
import time, numpy as np, gymnasium as gym
import anthro_stack.envs
from anthro_stack.safety import limits as L
env = gym.make("AnthroPush-v0"); env.reset(seed=0); env.action_space.seed(0)
core = env.unwrapped
env.reset(seed=1)
for _ in range(5): env.step(env.action_space.sample())
layer = core.layer; guard = layer.guard; target = core.target
T = {}
def wrap(obj, name, key):
    f = getattr(obj, name)
    def w(*a, **k):
        t = time.perf_counter(); r = f(*a, **k); T[key] = T.get(key, 0.0) + time.perf_counter() - t; return r
    setattr(obj, name, w)
wrap(target, "read_state", "read_state"); wrap(target, "write", "write")
wrap(layer.trajectory, "step_position", "ruckig_update"); wrap(guard, "tick", "guard_tick")
wrap(layer, "act", "act"); wrap(layer, "tick", "layer_tick")
wrap(target.scene, "step", "physics")
N = 140
t0 = time.perf_counter()
for _ in range(N):
    _, _, te, tr, _ = env.step(env.action_space.sample())
    if te or tr: env.reset()
tot = time.perf_counter() - t0
ticks = N * 20
print(f"per env step {tot/N*1e3:.3f} ms")
for k, v in sorted(T.items(), key=lambda x: -x[1]):
    print(f"  {k:14s} {v/N*1e6:8.1f} us/step  {v/ticks*1e6:7.2f} us/tick")
