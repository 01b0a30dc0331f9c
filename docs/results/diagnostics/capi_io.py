"""One-off diagnostic (#13): what the compiled stream's per-tick I/O costs inside compiled code
(``stream_read`` and ``stream_drive`` of ``anthro_stack.sim.scene``: PyBullet's C API on the
scene's own server), against the Python calls they stand for (``Scene.joint_states``,
``Scene.set_position_targets``), on AnthroPush-v0's scene at rest. Best of 5 blocks of 10 000
calls, us per call. Usage: python capi_io.py"""

import time

import numpy as np
from numba import njit

from anthro_stack.sim import Scene
from anthro_stack.sim.scene import POSITION_GAIN, VELOCITY_GAIN, stream_drive, stream_read

N = 10_000


@njit
def reads(stream, q, qd, n):
    for _ in range(n):
        stream_read(stream, q, qd)


@njit
def drives(stream, q, qd, n):
    for _ in range(n):
        stream_drive(stream, q, qd, 1.0 / 240.0)


def best_us(f) -> float:
    best = np.inf
    for _ in range(5):
        t = time.perf_counter()
        f()
        best = min(best, (time.perf_counter() - t) / N)
    return best * 1e6


with Scene(with_cube=True) as scene:
    stream = scene.position_stream(POSITION_GAIN, VELOCITY_GAIN)
    assert stream is not None, "no C API here"
    q, qd = scene.joint_states()
    scene.engage_position_motors(q)
    zero = np.zeros(8)
    reads(stream, q.copy(), qd.copy(), 10)
    drives(stream, q, zero, 10)

    def python_reads():
        for _ in range(N):
            scene.joint_states()

    def python_drives():
        for _ in range(N):
            scene.set_position_targets(q, POSITION_GAIN, VELOCITY_GAIN, qd=zero, dt=1.0 / 240.0)

    print(f"read   compiled {best_us(lambda: reads(stream, q.copy(), qd.copy(), N)):6.2f} us, "
          f"Python {best_us(python_reads):6.2f} us")  # fmt: skip
    print(f"drive  compiled {best_us(lambda: drives(stream, q, zero, N)):6.2f} us, "
          f"Python {best_us(python_drives):6.2f} us")  # fmt: skip
