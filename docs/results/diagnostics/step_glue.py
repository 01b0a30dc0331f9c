"""One-off diagnostic (#13): the Python between an AnthroPush-v0 step's compiled calls: 2000
uniform random steps (seed 0, after 100 warm-up steps, no resets), env.step's wall clock minus
the time of its compiled calls (each timed from Python around its call: the action's target
(`action_target`, or `_read_action_target` where the code has it), the guard's stream
(`stream_kernel`), the env's observation (`_observe`, where the code has it), the C-API joint
read and the trajectory's Ruckig samples). Usage: python step_glue.py [REPO]"""

import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym
import numpy as np

import anthro_stack.command as command
import anthro_stack.control.ruckig_c as ruckig_c
import anthro_stack.envs  # noqa: F401
import anthro_stack.envs.core as core
import anthro_stack.safety.guard as guard
import anthro_stack.sim.capi as capi

spent: dict[str, float] = {}


def wrap(module, name):
    f = getattr(module, name, None)
    if f is None:
        return

    def timed(*args):
        t = time.perf_counter()
        result = f(*args)
        spent[name] = spent.get(name, 0.0) + time.perf_counter() - t
        return result

    timed.overloads = f.overloads  # (the layer checks it)
    setattr(module, name, timed)


env = gym.make("AnthroPush-v0", disable_env_checker=True)
env.reset(seed=0)
actions = np.random.default_rng(0).uniform(-1, 1, (2100, 4))
for a in actions[:100]:
    env.step(a)
# (wrapped once every kernel is loaded: compiled code that calls them keeps its own reference)
first = "_read_action_target" if hasattr(command, "_read_action_target") else "action_target"
for module, name in (
    (command, first), (guard, "stream_kernel"), (core, "_observe"),
    (capi, "read_joint_states"), (ruckig_c, "positions_every"), (ruckig_c, "state_at"),
):  # fmt: skip
    wrap(module, name)
spent.clear()
t0 = time.perf_counter()
for a in actions[100:]:
    env.step(a)
total = time.perf_counter() - t0
inner = sum(spent.values())
n = 2000
print(f"env.step {1e6 * total / n:.1f} us, of it compiled calls {1e6 * inner / n:.1f} us:")
for name, s in spent.items():
    print(f"  {name:24s} {1e6 * s / n:7.1f} us")
print(f"Python between them {1e6 * (total - inner) / n:.1f} us a step")
