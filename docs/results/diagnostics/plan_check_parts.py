"""One-off diagnostic (#13): the compiled plan check's (path_check.pull_back) parts per action:
its arguments captured over 600 random AnthroPush-v0 actions (seed 0; the first 100 dropped),
its plans and the samples it tests recorded by a copy of its loop, then replayed: pull_back
per action, the Ruckig calculations, configuration_clear per tested sample (with the first
capture's floors and keep-out, and with the table's alone) and position_at.
Usage: python plan_check_parts.py [REPO] (REPO: a worktree whose code to time)."""
import sys
if len(sys.argv) > 1: sys.path.insert(0, sys.argv[1])
import time, numpy as np, gymnasium as gym, timeit
import anthro_stack.envs  # noqa
import anthro_stack.command as cmd
from anthro_stack.control import path_check, ruckig_c
from anthro_stack.control.clearance import configuration_clear, path_buffers
from anthro_stack.control.trajectory import check_times
from numba import njit
from numba.typed import List
caps = []; alive = []
orig = cmd.pull_back
class Capture:
    def __call__(self, planner, state, plans, target, previous, step, stride, bis, clr):
        layer = env.unwrapped.layer
        alive.append(layer.trajectory if layer is not None else None)
        caps.append((planner, state.copy(), plans, target.copy(), previous.copy(), step, stride, bis, clr))
        return orig(planner, state, plans, target, previous, step, stride, bis, clr)
    def __getattr__(self, name):
        return getattr(orig, name)
cmd.pull_back = Capture()
env = gym.make("AnthroPush-v0"); env.reset(seed=0); env.action_space.seed(0)
for i in range(600):
    _, _, te, tr, _ = env.step(env.action_space.sample())
    if te or tr: env.reset()
caps = caps[100:]

@njit
def record(planner, plan, state, target, step, stride, out_samples, out_count, clearance):
    # like _plan_clear, recording every tested sample
    n = target.size
    sample = np.empty(n); buffers = path_buffers(n - 1)
    if ruckig_c.calculate(planner, plan, 0, state, target) != 0:
        return False, out_count
    for t in check_times(ruckig_c.duration(plan), step, stride)[0]:
        ruckig_c.position_at(planner, plan, t, sample)
        out_samples[out_count, :] = sample; out_count += 1
        if not configuration_clear(sample, *clearance, buffers):
            return False, out_count
    return True, out_count

samples = np.empty((200000, 8)); count = 0; nplans = 0
plan_inputs = []  # (planner, plan, state, target, step, stride, clr)
for c in caps:
    planner, state, plans, target, previous, step, stride, bis, clr = c
    target = target.copy()
    plan_inputs.append((planner, plans[0], state, target.copy(), step, stride, clr))
    ok, count = record(planner, plans[0], state, target, step, stride, samples, count, clr); nplans += 1
    if ok: continue
    lo, hi = 0.0, 1.0
    for _ in range(bis):
        mid = 0.5 * (lo + hi)
        cand = previous + mid * (target - previous)
        plan_inputs.append((planner, plans[0], state, cand.copy(), step, stride, clr))
        ok, count = record(planner, plans[0], state, cand, step, stride, samples, count, clr); nplans += 1
        if ok: lo = mid
        else: hi = mid
samples = samples[:count].copy()
A = len(caps)
print(f"actions {A}, plans {nplans} ({nplans/A:.2f}/action), samples tested {count} ({count/A:.1f}/action, {count/nplans:.1f}/plan)")
clr0 = caps[0][8]
@njit
def clear_all(samples, clearance):
    buffers = path_buffers(samples.shape[1] - 1); k = 0
    for r in range(samples.shape[0]):
        k += configuration_clear(samples[r], *clearance, buffers)
    return k
def run_all():
    for c in caps:
        orig(c[0], c[1].copy(), c[2], c[3].copy(), c[4], c[5], c[6], c[7], c[8])
def calc_all():
    for pi in plan_inputs:
        ruckig_c.calculate(pi[0], pi[1], 0, pi[2], pi[3])
@njit
def pos_many(planner, plan, k, out):
    d = ruckig_c.duration(plan)
    for i in range(k):
        ruckig_c.position_at(planner, plan, d * i / k, out)
pi = plan_inputs[0]; ruckig_c.calculate(pi[0], pi[1], 0, pi[2], pi[3]); out = np.empty(8)
run_all(); calc_all(); clear_all(samples, clr0); pos_many(pi[0], pi[1], 10, out)
for _ in range(2):
    t = min(timeit.repeat(run_all, number=3, repeat=3)) / 3 / A * 1e6
    c1 = min(timeit.repeat(calc_all, number=3, repeat=3)) / 3 / A * 1e6
    cl = min(timeit.repeat(lambda: clear_all(samples, clr0), number=3, repeat=3)) / 3 / count * 1e6
    po = min(timeit.repeat(lambda: pos_many(pi[0], pi[1], 100000, out), number=1, repeat=3)) / 100000 * 1e6
    print(f"pull_back {t:.1f} us/action; calcs {c1:.1f} us/action; clear {cl:.3f} us/sample ({cl*count/A:.1f}/action); position_at {po:.3f} us ({po*count/A:.1f}/action)")
a = list(clr0); nb = a[-1].copy(); nb[:] = False; a[-1] = nb; a = tuple(a)
clear_all(samples, a)
print("boxes_above in capture 0:", clr0[-1], "fraction of captures with any:", np.mean([c[8][-1].any() for c in caps]))
t = min(timeit.repeat(lambda: clear_all(samples, a), number=3, repeat=3)) / 3 / count * 1e6
print(f"clear, table alone {t:.3f} us/sample")
