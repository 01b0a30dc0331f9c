"""One-off diagnostic (#14 jerk): per-step action changes of a policy vs the expert on the same seeds."""
import sys
import numpy as np
from anthro_stack import deploy

task, policy, n, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])

class Logged:
    def __init__(self, inner):
        self.inner, self.actions = inner, []
        self.command_state, self.clip_limit, self.action_mode = inner.command_state, inner.clip_limit, inner.action_mode
        self.robot = inner.robot
    def reset(self):
        self.inner.reset(); self.actions.append([])
    def act_obs(self, obs):
        a = np.asarray(self.inner.act_obs(obs), dtype=float); self.actions[-1].append(a); return a

for name in ("expert", policy):
    ag = Logged(deploy.make_policy(task, name))
    r = deploy.run(task, ag, n, seed, capture=deploy.Capture(progress=False))
    s = r.summary()
    da = [np.abs(np.diff(np.array(e)[:, :3], axis=0)).mean() for e in ag.actions]
    dda = [np.abs(np.diff(np.array(e)[:, :3], n=2, axis=0)).mean() for e in ag.actions]
    mag = [np.linalg.norm(np.array(e)[:, :3], axis=1).mean() for e in ag.actions]
    sat = [(np.abs(np.array(e)[:, :3]) > 0.99).mean() for e in ag.actions]
    jer = [m.rms_jerk for m in r.metrics]
    print(f"{name}: success {s['success_rate']:.2f} return {s['mean_return']:.2f} jerk {s['rms_jerk']:.2f} acc {s['rms_acceleration']:.3f} "
          f"|da| {np.mean(da):.3f} |d2a| {np.mean(dda):.3f} |a| {np.mean(mag):.3f} sat {np.mean(sat):.2f} corr(jerk,|da|) {np.corrcoef(jer, da)[0,1]:.2f}")
