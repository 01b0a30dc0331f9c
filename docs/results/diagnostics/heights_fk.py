"""One-off diagnostic (#13): chain.joint_heights_into (the frames' third rows) against
chain.joint_frames_into (the whole frames) on 1000 random configurations of the arm: equal
heights (bit for bit), and ns a configuration of each (best of 5, twice, alternated).
Usage: python heights_fk.py"""
import numpy as np, timeit
from numba import njit
from anthro_stack.control.chain import joint_heights_into, joint_frames_into
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.robot import load_robot
k = ArmKinematics(robot=load_robot()); c = k.chain
R_joint, p_joint, axis = c.R_joint, c.p_joint, c.axis
n = axis.shape[0]
@njit
def full(qs, out):
    o, a, fR, fp, w = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((4, 3, 3))
    for i in range(qs.shape[0]):
        joint_frames_into(R_joint, p_joint, axis, qs[i], o, a, fR, fp, w)
        out[i] = fp[n - 1, 2]
@njit
def zonly(qs, out):
    rows, h, rot = np.empty((n, 3)), np.empty(n), np.empty((3, 3))
    for i in range(qs.shape[0]):
        joint_heights_into(R_joint, p_joint, axis, qs[i], rows, h, rot)
        out[i] = h[n - 1]
qs = np.random.default_rng(0).uniform(-1, 1, (1000, n)); o1 = np.empty(1000); o2 = np.empty(1000)
full(qs, o1); zonly(qs, o2); print("equal", np.array_equal(o1, o2))
for f in (full, zonly, full, zonly):
    print(f.__name__, min(timeit.repeat(lambda: f(qs, o1), number=50, repeat=5)) / 50 / 1000 * 1e9, "ns")
