"""One-off diagnostic (#13): what PyBullet itself costs a streamed control tick, on our scene
(arm + cube) at rest: each call alone and read + write + step in a bare loop (best of 3 runs of
6000), and a scene rebuild (an env reset) with its ``loadURDF`` alone. Usage: python
stream_floor.py"""
import time

import numpy as np
import pybullet as p

from anthro_stack.robot import load_robot
from anthro_stack.sim import Scene
from anthro_stack.sim.pybullet_hooks import c_stdout_silenced

home = np.array([*load_robot().home, 0.005])


def best_us(f, n=6000):
    out = []
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(n):
            f()
        out.append((time.perf_counter() - t) / n * 1e6)
    return min(out)


with Scene(with_cube=True) as s:
    s.reset_joints(home)
    s.engage_position_motors(home)
    cid, rob, idx = s._cid, s.robot, s.indices
    tl, z, f, g, gv = home.tolist(), [0.0] * 8, [100.0] * 8, [0.1] * 8, [1.0] * 8

    def step():
        p.stepSimulation(physicsClientId=cid)

    def read():
        p.getJointStates(rob, idx, physicsClientId=cid)

    def write():
        p.setJointMotorControlArray(rob, idx, p.POSITION_CONTROL, targetPositions=tl,
                                    targetVelocities=z, forces=f, positionGains=g,
                                    velocityGains=gv, physicsClientId=cid)  # fmt: skip

    physics = best_us(step)
    print(f"stepSimulation {physics:.1f} us, getJointStates {best_us(read):.2f} us, "
          f"setJointMotorControlArray {best_us(write):.2f} us")  # fmt: skip
    tick = best_us(lambda: (read(), write(), step()))
    print(f"read + write + step {tick:.1f} us: {tick - physics:.1f} us beside the physics")
    rebuild = best_us(s.rebuild, 30) / 1e3
    flags = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_MERGE_FIXED_LINKS
    with c_stdout_silenced():
        load = best_us(lambda: s.client.loadURDF(str(load_robot().urdf_path), useFixedBase=True,
                                                 flags=flags), 30) / 1e3  # fmt: skip
    print(f"scene rebuild {rebuild:.1f} ms, of which loadURDF {load:.1f} ms")
