"""How often the guard latches a fault in an episode: uniformly random actions on the command
layer (the paper's clip 0.5 m, clip mode), and a run's policy (its own clip) with the paper's
exploration (noise 0.2, random actions 30 %). Usage: python fault_rate.py [RUN] [N]"""
import sys
from collections import Counter
from pathlib import Path
import numpy as np, gymnasium as gym
import anthro_stack  # noqa

def count(env, act, n, seed0, options):
    u = env.unwrapped; faults = Counter(); steps = []
    for i in range(n):
        obs, _ = env.reset(seed=seed0 + i, options=options)
        for k in range(150):
            obs, *_ = env.step(act(obs).astype(np.float32))
            if u.layer.guard.fault:
                faults[u.layer.guard.fault.split(":")[0] + ": " + u.layer.guard.fault.split(":")[1].split(" measured")[0]] += 1
                steps.append(k); break
    return faults, steps

n = int(sys.argv[2]) if len(sys.argv) > 2 else 50
rng = np.random.default_rng(0)
env = gym.make("AnthroPush-v0")
f, s = count(env, lambda o: rng.uniform(-0.5, 0.5, 4), n, 2_000_000, {"clip_limit": 0.5, "action_mode": "clip"})
print(f"random actions, clip 0.5 m: {sum(f.values())}/{n} episodes faulted {dict(f)}; fault steps {sorted(s)}")
if len(sys.argv) > 1 and sys.argv[1] != "-":
    from anthro_stack.analysis import _load
    env, agent, gamma, limit, mode = _load(Path(sys.argv[1]), None)
    def explore(o):
        if rng.random() < 0.3:
            return rng.uniform(-1, 1, 4)
        a = agent.act(o["observation"], o["desired_goal"])
        return np.clip(a + rng.normal(0, 0.2, 4), -1, 1)
    f, s = count(env, lambda o: agent.act(o["observation"], o["desired_goal"]), n, 1_000_000, {"clip_limit": limit, "action_mode": mode})
    print(f"{sys.argv[1]} policy (eval): {sum(f.values())}/{n} faulted {dict(f)}; steps {sorted(s)}")
    f, s = count(env, explore, n, 3_000_000, {"clip_limit": limit, "action_mode": mode})
    print(f"{sys.argv[1]} policy with the paper's exploration: {sum(f.values())}/{n} faulted {dict(f)}; steps {sorted(s)}")
