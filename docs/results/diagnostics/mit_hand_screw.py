"""One-off diagnostic (#16 hand): under the realistic profile (MIT motors), the hand's peak
measured speed per episode of a policy, now that the MIT hand drives the lead screw's nut
(``MitMotors``, ``Scene.drive_hand``). Same episodes and threshold as ``mit_hand.py``.
Usage: python mit_hand_screw.py TASK POLICY EPISODES SEED. Run on the code of the commit that
added it."""
import sys

import numpy as np

from anthro_stack import deploy
from anthro_stack.sim import motors as mm

task, policy, n, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
peaks: list[float] = []
advance = mm.MitMotors.advance


def recorded(self, *args, **kwargs):
    s = self.scene
    states = s.joint_states

    def joint_states():
        q, v = states()
        peaks[-1] = max(peaks[-1], abs(float(v[-1])))
        return q, v

    s.joint_states = joint_states
    try:
        advance(self, *args, **kwargs)
    finally:
        del s.joint_states


mm.MitMotors.advance = recorded
agent = deploy.make_policy(task, policy)


class Count:
    def __init__(self, a):
        self.a = a
        self.clip_limit, self.action_mode = a.clip_limit, a.action_mode
        self.command_state, self.robot = a.command_state, a.robot

    def reset(self):
        peaks.append(0.0)
        self.a.reset()

    def act_obs(self, o):
        return self.a.act_obs(o)


r = deploy.run(task, Count(agent), n, seed, capture=deploy.Capture(progress=False), randomization="realistic")
pk = np.array(peaks)
print(
    f"screw: success {r.success_rate:.2f}, hand peak speed median {np.median(pk):.3f} "
    f"max {pk.max():.3f} m/s, episodes above 0.30 m/s (2x the hand's URDF speed) "
    f"{int((pk > 0.30).sum())}/{n}"
)
