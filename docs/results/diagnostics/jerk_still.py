"""One-off diagnostic (#14 jerk): the post-success jerk floor - the policy until its first
success, then a zero action (hand target = measured hand) or the policy, on the same seeds."""
import sys
import gymnasium as gym
import numpy as np
from anthro_stack import deploy
from anthro_stack.envs import ENV_IDS

task, policy, n, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
agent = deploy.make_policy(task, policy)
env = gym.make(ENV_IDS[task], command_state=agent.command_state)
for mode in ("policy", "zero"):
    post, kept = [], []
    for i in range(n):
        obs, _ = env.reset(seed=seed + i, options={"clip_limit": agent.clip_limit, "action_mode": agent.action_mode})
        agent.reset(); tgt = env.unwrapped.target; log = []; tgt.log = log
        ticks, first, ok = [], None, False
        for t in range(env.spec.max_episode_steps):
            a = agent.act_obs(obs)
            if first is not None and mode == "zero":
                a = np.zeros_like(a); a[3] = agent.act_obs(obs)[3]
            obs, r, term, trunc, info = env.step(a.astype(np.float32)); ticks.append(len(log))
            if first is None and info["is_success"]: first = t
            ok = info["is_success"]
        tgt.log = None
        if first is None: continue
        Q = np.array([c.position[:7] for c in log]); J = np.diff(Q, n=3, axis=0) / tgt.dt**3
        k = ticks[first] - 3
        post.append(np.sqrt((J[k:] ** 2).mean())); kept.append(ok)
    print(f"{mode} after success: rms jerk {np.mean(post):.1f}, still at goal at the end {np.mean(kept):.2f}")
