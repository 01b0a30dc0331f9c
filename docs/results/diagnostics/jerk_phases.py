"""One-off diagnostic (#14 jerk): RMS commanded jerk before and after the first success, and
the share of the episode's jerk energy after it, for a policy and the expert on the same seeds."""
import sys
import gymnasium as gym
import numpy as np
from anthro_stack import deploy
from anthro_stack.envs import ENV_IDS

task, policy, n, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
for name in ("expert", policy):
    agent = deploy.make_policy(task, name)
    env = gym.make(ENV_IDS[task], command_state=agent.command_state)
    pre, post, share, still, amag_post = [], [], [], [], []
    for i in range(n):
        obs, _ = env.reset(seed=seed + i, options={"clip_limit": agent.clip_limit, "action_mode": agent.action_mode})
        agent.reset(); tgt = env.unwrapped.target; log = []; tgt.log = log
        ticks, first, acts = [], None, []
        for t in range(env.spec.max_episode_steps):
            a = agent.act_obs(obs); acts.append(a * agent.clip_limit)
            obs, r, term, trunc, info = env.step(a.astype(np.float32)); ticks.append(len(log))
            if first is None and info["is_success"]: first = t
            if term or trunc: break
        tgt.log = None
        Q = np.array([c.position[:7] for c in log]); dt = tgt.dt
        J = np.diff(Q, n=3, axis=0) / dt**3
        if first is None: continue
        k = ticks[first] - 3
        e_pre, e_post = (J[:k] ** 2).sum(), (J[k:] ** 2).sum()
        pre.append(np.sqrt(e_pre / max(k * 7, 1))); post.append(np.sqrt(e_post / max((len(J) - k) * 7, 1)))
        share.append(e_post / (e_pre + e_post)); still.append(1 - first / len(ticks))
        amag_post.append(np.linalg.norm(np.array(acts)[first:, :3], axis=1).mean())
    env.close()
    print(f"{name}: rms jerk before success {np.mean(pre):.1f}, after {np.mean(post):.1f}; share of jerk energy after success {np.mean(share):.2f} "
          f"over {np.mean(still):.2f} of the episode; |hand step| after success {1000*np.mean(amag_post):.2f} mm")
