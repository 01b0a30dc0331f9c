"""Process-wide hooks around PyBullet's C library: what it prints to stdout dropped
(:func:`c_stdout_silenced`; it prints on connect and on every URDF load with merged links) and
every physics step timed (:func:`timed_physics`, for benchmarks).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import time
from collections.abc import Iterator

import pybullet as p


@contextlib.contextmanager
def c_stdout_silenced(active: bool = True) -> Iterator[None]:
    """Drop what C code prints to stdout inside the block (file-descriptor level; C's stdio
    buffer is flushed on both sides so nothing leaks out later). Another thread's prints in
    that window are dropped too: scenes are built before any control thread starts."""
    if not active:
        yield
        return
    libc = ctypes.CDLL(None)
    sys.stdout.flush()
    libc.fflush(None)
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        libc.fflush(None)
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


@contextlib.contextmanager
def timed_physics() -> Iterator[list[float]]:
    """Time every ``pybullet.stepSimulation`` call in the block, by anyone in this process
    (our scene and other PyBullet users such as panda-gym call it through the module). Yields
    a one-element list holding the seconds spent so far. For benchmarks."""
    spent = [0.0]
    step = p.stepSimulation

    def timed(*args: object, **kwargs: object) -> object:
        t0 = time.perf_counter()
        out = step(*args, **kwargs)
        spent[0] += time.perf_counter() - t0
        return out

    p.stepSimulation = timed
    try:
        yield spent
    finally:
        p.stepSimulation = step
