"""One-off diagnostic (#13): what an AnthroPush-v0 observation costs outside the physics, in µs
a call, best of 3 runs of 20 000 calls at one state (after 5 zero actions; the machine's
caches stay warm, so these are lower than inside a live step): AnthroEnv._observation and its
parts (the target's joint read, the scene's cube state and Euler angles, the builder), and the
step's success test. Usage: python observation_parts.py [REPO] (REPO: a worktree whose code to
time, default this one)."""

import sys

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import time

import gymnasium as gym
import numpy as np

import anthro_stack
import anthro_stack.envs

env = gym.make("AnthroPush-v0", disable_env_checker=True)
env.reset(seed=0)
for _ in range(5):
    env.step(np.zeros(4))
u = env.unwrapped
state = u.target.read_state()
pos, quat, lin, ang = u.scene.cube_state()
rpy = u.scene.euler(quat)


def best(f, n=20000):
    f()
    runs = []
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        runs.append((time.perf_counter() - t0) / n * 1e6)
    return min(runs)


print(f"code: {anthro_stack.__file__}")
for name, f in (
    ("AnthroEnv._observation", u._observation),
    ("  target.read_state", u.target.read_state),
    ("  scene.cube_state", u.scene.cube_state),
    ("  scene.euler", lambda: u.scene.euler(quat)),
    (
        "  observer.build",
        lambda: u.observer.build(state.position, state.velocity, pos, rpy, lin, ang),
    ),
    ("task.is_success", lambda: u.task.is_success(pos, u.task.goal)),
):
    print(f"{name:28s} {best(f):6.2f} us")
env.close()
