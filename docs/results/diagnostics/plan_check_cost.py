"""One-off diagnostic (#13): what the compiled plan check (path_check.pull_back) costs an
action: its arguments captured over 600 random AnthroPush-v0 actions (seed 0; the first 100
dropped), replayed: pull_back per action, one Ruckig calculation of the first target alone,
and the mean duration of the first plan (samples a plan = duration / path_step).
Usage: python plan_check_cost.py"""
import time, numpy as np, gymnasium as gym, timeit
import anthro_stack.envs  # noqa
import anthro_stack.command as cmd
from anthro_stack.control import path_check, ruckig_c
from numba import njit
caps = []; alive = []
orig = cmd.pull_back
class Capture:  # (pull_back's calls recorded; numba's attributes, e.g. signatures, passed on)
    def __call__(self, planner, state, plans, target, previous, step, stride, bis, clr):
        layer = env.unwrapped.layer  # (its plans stay allocated; None while the first one builds)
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
def calc_count(planner, state, plans, target, previous, step, bis):
    # plans, durations and sample counts of what pull_back would check
    return ruckig_c.calculate(planner, plans[0], 0, state, target), ruckig_c.duration(plans[0])
def run_all():
    for c in caps:
        orig(c[0], c[1].copy(), c[2], c[3].copy(), c[4], c[5], c[6], c[7], c[8])
def calc_all():
    for c in caps:
        ruckig_c.calculate(c[0], c[2][0], 0, c[1], c[3])
run_all(); calc_all()
durs = [calc_count(c[0], c[1], c[2], c[3], c[4], c[5], c[7])[1] for c in caps]
print("actions", len(caps), "first-plan duration mean", np.mean(durs), "samples/plan", np.mean(durs) / caps[0][5], "step", caps[0][5], "bisections", caps[0][7])
for _ in range(2):
    t = min(timeit.repeat(run_all, number=3, repeat=3)) / 3 / len(caps) * 1e6
    c1 = min(timeit.repeat(calc_all, number=3, repeat=3)) / 3 / len(caps) * 1e6
    print(f"pull_back {t:.1f} us/action; one calc of the first target {c1:.1f} us")
