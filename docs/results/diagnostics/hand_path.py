"""Where the hand goes: per episode, the hand's mean position, its lowest height, its closest
approach to the cube, and the action's mean (dx, dy, dz). Usage: python hand_path.py RUN [N]"""
import sys
import numpy as np
from pathlib import Path
from anthro_stack.analysis import _load
run = Path(sys.argv[1]); n = int(sys.argv[2]) if len(sys.argv) > 2 else 5
env, agent, gamma, limit, mode = _load(run, None)
print(f"{run.name}: clip {limit} ({mode})")
for s in range(1_000_000, 1_000_000 + n):
    obs, _ = env.reset(seed=s, options={"clip_limit": limit, "action_mode": mode})
    hands, acts, dist = [], [], []
    for _ in range(150):
        a = agent.act(obs["observation"], obs["desired_goal"])
        acts.append(a)
        obs, *_ = env.step(a.astype(np.float32))
        h = obs["observation"][:3]
        hands.append(h); dist.append(np.linalg.norm(h - obs["achieved_goal"]))
    H = np.array(hands); A = np.array(acts)
    print(f"seed {s}: hand mean {H.mean(0).round(3)}, last {H[-1].round(3)}, min z {H[:,2].min():.3f}, "
          f"closest to cube {min(dist):.3f} m, mean action {A.mean(0)[:3].round(3)}, |a| {np.abs(A[:, :3]).mean():.3f}")
