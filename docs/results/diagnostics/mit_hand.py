"""One-off diagnostic (#16 hand): under the realistic profile (MIT motors), the hand's peak
measured speed per episode of a policy, with the MIT law as is or with a lead-screw brake
(an implicit velocity motor at rest on the hand, force F, engaged on substeps where the MIT
force on the hand is below DRIVE N). Usage: task policy episodes seed F DRIVE (F 0: no brake)
Run on the code of 7dc5879 (the MIT path is the same at 4990531)."""
import sys
import numpy as np
import pybullet as p
from anthro_stack import deploy
from anthro_stack.sim import motors as mm

task, policy, n, seed, F, DRIVE = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6])
peaks = []
orig_step_hook = None

def advance(self, q, v, kp, kd, tau_ff, duration):
    kp_ = np.minimum(kp, self.kp_cap); kd_ = np.minimum(kd, self.kd_cap)
    s = self.scene; nominal = s.config.time_step
    nsub = self.substeps * max(1, round(duration / nominal)); h = duration / nsub
    s.set_time_step(h)
    q, v, tau_ff = (np.ascontiguousarray(x, dtype=np.float64) for x in (q, v, tau_ff))
    hand = s.hand_index
    for _ in range(nsub):
        qm, vm = s.joint_states()
        peaks[-1] = max(peaks[-1], abs(vm[-1]))
        tau = mm.mit_torque(q, v, qm, vm, kp_, kd_, tau_ff, self.max_torque, self.no_load_speed,
                            float(self.friction), self.inertia, h)
        if F > 0:
            brake = F if abs(tau[-1]) < DRIVE else 0.0
            p.setJointMotorControl2(s.robot, hand, p.VELOCITY_CONTROL, targetVelocity=0.0, force=brake, physicsClientId=s._cid)
        s.apply_torques(tau); s.step()
    s.set_time_step(nominal)
mm.MitMotors.advance = advance

agent = deploy.make_policy(task, policy)
class Count:
    def __init__(self, a): self.a = a; self.clip_limit, self.action_mode, self.command_state, self.robot = a.clip_limit, a.action_mode, a.command_state, a.robot
    def reset(self): peaks.append(0.0); self.a.reset()
    def act_obs(self, o): return self.a.act_obs(o)
r = deploy.run(task, Count(agent), n, seed, capture=deploy.Capture(progress=False), randomization="realistic")
pk = np.array(peaks)
print(f"F={F} drive<{DRIVE}: success {r.success_rate:.2f}, hand peak speed median {np.median(pk):.3f} max {pk.max():.3f} m/s, episodes above 0.30 m/s {int((pk > 0.30).sum())}/{n}")
