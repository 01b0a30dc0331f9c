"""One-off diagnostic (#13): the Python-level cost of one joint read of the scene, through
the pybullet module (getJointStates, what Scene.joint_states did before 0835efc) against the
compiled C-API read (what it does now where the scene has the C API): 3 x 20 000 calls each,
us per call; the two reads are checked equal first.
Usage: python joint_states_call.py"""

import time

import numpy as np
import pybullet as p

from anthro_stack.sim import Scene, capi

scene = Scene(with_cube=True, visuals=False)
assert scene.capi is not None, capi.unavailable()
slots, handle = np.zeros(2, dtype=np.uint64), np.uint64(scene.capi)


def module_read():
    states = p.getJointStates(scene.robot, scene.indices, physicsClientId=scene._cid)
    q, qd, _, _ = zip(*states, strict=True)
    return np.array(q), np.array(qd)


def compiled_read():
    q, qd = np.empty(8), np.empty(8)
    capi.read_joint_states(handle, scene.robot, scene._q_index, scene._u_index, slots, q, qd)
    return q, qd


a, b = module_read(), compiled_read()
assert a[0].tolist() == b[0].tolist() and a[1].tolist() == b[1].tolist()
for read in (module_read, compiled_read):
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(20000):
            read()
        print(f"{read.__name__:<14} {(time.perf_counter() - t) / 20000 * 1e6:.2f} us")
