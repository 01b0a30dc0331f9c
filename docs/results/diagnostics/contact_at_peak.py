"""One-off diagnostic (#12): for one stream of ``anthro-stack bench contact-audit``, each control
tick where a joint's measured speed passes 1.2x its configured limit, with what the arm touches
then (link, other body, normal force, contact normal). Usage: python contact_at_peak.py TASK
STREAM INDEX (INDEX: the stream's position in the audit's job list, its seed 7 000 000 + INDEX;
push streams are 0-19, pick-and-place 20-39), e.g. ``push random-9 9``,
``pick_and_place reversal-15 35``."""
import sys

import gymnasium as gym
import numpy as np
import pybullet as p

import anthro_stack.envs  # noqa: F401
from anthro_stack.bench.contact_audit import action_streams
from anthro_stack.envs import ENV_IDS
from anthro_stack.robot import load_robot
JOINTS = load_robot().commanded

task, stream, index = sys.argv[1], sys.argv[2], int(sys.argv[3])
actions = dict(action_streams(20))[stream]
env = gym.make(ENV_IDS[task])
core = env.unwrapped
target = core.target
v_cfg = np.array(core.config.max_velocity)
write = target.write
step = [0]


def write_and_look(cmd):
    write(cmd)
    s = target.scene
    _, qd = s.joint_states()
    r = np.abs(qd) / v_cfg
    if r.max() <= 1.2:
        return
    j = int(np.argmax(r))
    names = {i: p.getJointInfo(s.robot, i, physicsClientId=s._cid)[12].decode()
             for i in range(p.getNumJoints(s.robot, physicsClientId=s._cid))}  # fmt: skip
    touches = [
        f"{names.get(c[3], c[3])}-{'cube' if c[2] == s.cube else 'table'} {c[9]:.0f} N "
        f"n=({c[7][0]:+.2f},{c[7][1]:+.2f},{c[7][2]:+.2f})"
        for c in p.getContactPoints(bodyA=s.robot, physicsClientId=s._cid)
    ]
    print(f"step {step[0]}: {JOINTS[j]} {r[j]:.2f}x (commanded {cmd.velocity[j]:+.2f}, measured "
          f"{qd[j]:+.2f}); " + "; ".join(touches))  # fmt: skip


target.write = write_and_look
env.reset(seed=7_000_000 + index)
for i, a in enumerate(actions):
    step[0] = i
    env.step(a)
