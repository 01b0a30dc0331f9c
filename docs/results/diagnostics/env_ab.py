"""One-off diagnostic (#13): AnthroPush-v0 env steps/s of the code in REPO, for A/B pairs of
commits (each a worktree; alternate them in separate processes): 50 warm-up steps, then 1500
timed random-action steps (action space seeded 0), a reset at every episode end.
Usage: python env_ab.py REPO [ENV_ID]"""

import sys

sys.path.insert(0, sys.argv[1])

import time

import gymnasium as gym

import anthro_stack
import anthro_stack.envs  # (registers the ids)

assert anthro_stack.__file__.startswith(sys.argv[1]), anthro_stack.__file__
env = gym.make(sys.argv[2] if len(sys.argv) > 2 else "AnthroPush-v0")
env.reset(seed=0)
env.action_space.seed(0)
for _ in range(50):
    env.step(env.action_space.sample())
env.reset(seed=0)
t = time.perf_counter()
for _ in range(1500):
    _, _, term, trunc, _ = env.step(env.action_space.sample())
    if term or trunc:
        env.reset()
print(f"{1500 / (time.perf_counter() - t):.1f}")
