"""One-off diagnostic (#13): an episode trace to compare commits bit for bit: 800 uniform random
steps (seed 3) of AnthroPush-v0 and of AnthroPickAndPlace-v0, a reset at each episode end and
every 150 steps, each step's observation, achieved and desired goal and reward concatenated into
OUT.npy. Compare two with numpy.array_equal (and of numpy.signbit). Usage: python
episode_trace.py REPO OUT.npy."""
import sys
sys.path.insert(0, sys.argv[1])
import numpy as np, gymnasium as gym
import anthro_stack
assert anthro_stack.__file__.startswith(sys.argv[1]), anthro_stack.__file__
rows = []
for env_id in ("AnthroPush-v0", "AnthroPickAndPlace-v0"):
    env = gym.make(env_id)
    obs, _ = env.reset(seed=3)
    env.action_space.seed(3)
    for i in range(800):
        obs, r, te, tr, info = env.step(env.action_space.sample())
        rows.append(np.concatenate([obs["observation"], obs["achieved_goal"], obs["desired_goal"], [r]]))
        if te or tr or i % 150 == 149:
            obs, _ = env.reset()
    env.close()
np.save(sys.argv[2], np.concatenate(rows))
print(np.concatenate(rows).shape)
