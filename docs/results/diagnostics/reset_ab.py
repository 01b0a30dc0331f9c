"""One-off diagnostic (#13): the reset time of AnthroPush-v0 [ms], best of 5 x 20 resets, with
the code of the worktree given as the first argument. Usage: python reset_ab.py WORKTREE"""
import sys, time
sys.path.insert(0, sys.argv[1])
import gymnasium as gym
import anthro_stack  # noqa
env = gym.make("AnthroPush-v0", disable_env_checker=True)
env.reset(seed=0)
best = 1e9
for k in range(5):
    t = time.perf_counter()
    for i in range(20):
        env.reset(seed=i)
    best = min(best, (time.perf_counter() - t) / 20)
print(f"{best*1e3:.2f}")
