"""Ruckig's calculation and sampling for compiled code (the vendored sources in ``_ruckig``).

Ruckig's Python binding costs a Python call per plan and per sample, with lists built for each
state: the command layer's clearance step plans ~3 times an action and samples ~18 points, and
the stream samples 20 ticks, so the binding's calls cost more than the planning itself.
:func:`load` builds Ruckig's C++ sources (the version the binding has, ``_ruckig/README.md``)
and a C shim (``_ruckig/shim.cpp``) once per machine into the user's cache
(:mod:`anthro_stack.native`) and registers the shim's functions for numba, so compiled code
(:func:`calculate`, :func:`state_at`, :func:`positions_every`, and the clearance step's plan
check in :mod:`anthro_stack.control.path_check`) plans and samples with no Python between.

On load, plans of fixed test inputs are compared with the installed binding's, bit for bit
(durations and sampled states); where the build fails, there is no C++ compiler or a plan
differs, :func:`load` returns None and :func:`unavailable` says why: callers keep the binding.
Handles (a planner, a plan) are C pointers passed as ``uint64``.
"""

from __future__ import annotations

import ctypes
import functools
import weakref
from importlib import metadata
from pathlib import Path
from typing import Any

import llvmlite.binding as llvm
import numpy as np
import ruckig
from numba import njit, types

import anthro_stack.native as native

#: the shim's result codes besides Ruckig's own (``ruckig.Result``: 0 working, < 0 errors)
RUCKIG_ERROR = -1000  # the calculation raised ruckig's RuckigError
OTHER_ERROR = -1001  # another C++ exception
#: control interfaces (the shim's numbering)
POSITION, VELOCITY = 0, 1

_SOURCE = Path(__file__).with_name("_ruckig")
# Ruckig's release build (CMake's Release: -O3 -DNDEBUG), C++20 as its CMakeLists asks; no
# contraction into fused multiply-adds, which would round differently from the binding's
# wheel (built for baseline x86-64, which has none).
_FLAGS = ("-O3", "-DNDEBUG", "-std=c++20", "-ffp-contract=off")

u64, i32, f64 = types.uint64, types.intc, types.double
_SIGNATURES = {
    "ak_calculate": i32(u64, u64, i32, u64, u64, u64, u64),
    "ak_duration": f64(u64),
    "ak_at_time": types.void(u64, u64, f64, u64, u64, u64),
}
del u64, i32, f64
_calculate: Any = types.ExternalFunction("ak_calculate", _SIGNATURES["ak_calculate"])
_duration: Any = types.ExternalFunction("ak_duration", _SIGNATURES["ak_duration"])
_at_time: Any = types.ExternalFunction("ak_at_time", _SIGNATURES["ak_at_time"])


@functools.cache
def _library() -> tuple[ctypes.CDLL | None, str]:
    sources = [*sorted((_SOURCE / "src").glob("*.cpp")), _SOURCE / "shim.cpp"]
    path, why = native.build(
        "ruckig",
        sources,
        "c++",
        _FLAGS,
        include=_SOURCE / "include",
        key=metadata.version("ruckig").encode(),
    )
    if path is None:
        return None, why
    try:
        lib = ctypes.CDLL(str(path))
    except OSError as exc:
        return None, f"cannot load {path}: {exc}"
    P, D, S = ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t
    lib.ak_planner_new.argtypes, lib.ak_planner_new.restype = [S, D, D, D], P
    lib.ak_planner_free.argtypes, lib.ak_planner_free.restype = [P], None
    lib.ak_plan_new.argtypes, lib.ak_plan_new.restype = [S], P
    lib.ak_plan_free.argtypes, lib.ak_plan_free.restype = [P], None
    lib.ak_calculate.argtypes = [P, P, ctypes.c_int, D, D, D, D]
    lib.ak_calculate.restype = ctypes.c_int
    lib.ak_duration.argtypes, lib.ak_duration.restype = [P], ctypes.c_double
    lib.ak_at_time.argtypes, lib.ak_at_time.restype = [P, P, ctypes.c_double, D, D, D], None
    lib.ak_last_error.argtypes, lib.ak_last_error.restype = [ctypes.c_char_p, S], S
    why = _differs_from_binding(lib)
    if why:
        return None, why
    # (numba links the compiled callers by name: the addresses are registered before any of
    # them compiles or loads from numba's cache)
    for name in _SIGNATURES:
        llvm.add_symbol(name, ctypes.cast(getattr(lib, name), ctypes.c_void_p).value)
    return lib, ""


def _doubles(x: np.ndarray) -> Any:
    return x.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _differs_from_binding(lib: ctypes.CDLL) -> str:
    """ "" if plans of fixed inputs (both interfaces, from rest and in motion, short and long
    moves) are the binding's bit for bit, else what differs."""
    rng = np.random.default_rng(20261218)
    n = 8
    limits = [rng.uniform(lo, hi, n) for lo, hi in ((0.5, 3.0), (2.0, 20.0), (20.0, 300.0))]
    planner = lib.ak_planner_new(n, *map(_doubles, limits))
    plan = lib.ak_plan_new(n)
    otg, inp, ref = ruckig.Ruckig(n), ruckig.InputParameter(n), ruckig.Trajectory(n)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = (x.tolist() for x in limits)
    out = [np.empty(n) for _ in range(3)]
    try:
        for k in range(12):
            state = rng.uniform(-1.0, 1.0, (3, n)) * np.stack([np.full(n, 2.0), *limits[:2]]) * 0.5
            if k % 3 == 0:
                state[1:] = 0.0
            target = state[0] + rng.normal(0.0, 0.5 if k % 2 else 0.05, n)
            interface = VELOCITY if k % 4 == 3 else POSITION
            inp.control_interface = (
                ruckig.ControlInterface.Velocity
                if interface == VELOCITY
                else ruckig.ControlInterface.Position
            )
            inp.current_position, inp.current_velocity, inp.current_acceleration = state.tolist()
            inp.target_position = target.tolist()
            want = int(otg.calculate(inp, ref).value)
            got = lib.ak_calculate(planner, plan, interface, *map(_doubles, (*state, target)))
            if got != want or ref.duration != lib.ak_duration(plan):
                return f"the compiled Ruckig's plan {k} differs from the binding's"
            for t in np.linspace(0.0, 1.1 * ref.duration, 5).tolist():
                lib.ak_at_time(planner, plan, t, *map(_doubles, out))
                if any(r != o.tolist() for r, o in zip(ref.at_time(t), out, strict=True)):
                    return f"the compiled Ruckig's plan {k} at {t} s differs from the binding's"
    finally:
        lib.ak_plan_free(plan)
        lib.ak_planner_free(planner)
    return ""


def load() -> ctypes.CDLL | None:
    """The compiled Ruckig (built now if this machine has none yet), or None."""
    return _library()[0]


def unavailable() -> str:
    """Why :func:`load` returns None on this machine ("" when it does not)."""
    return _library()[1]


def last_error() -> str:
    """The message of the last calculation that raised (in this thread)."""
    lib = load()
    if lib is None:
        return ""
    buffer = ctypes.create_string_buffer(512)
    lib.ak_last_error(buffer, len(buffer))
    return buffer.value.decode(errors="replace")


class Planner:
    """A Ruckig calculator with fixed limits, and the plans it made, in compiled memory (freed
    with this object). Needs :func:`load`.

    Args:
        max_velocity, max_acceleration, max_jerk: per degree of freedom, shape (n,) (SI units
            of each axis: rad/s, rad/s^2, rad/s^3 or m/...).
    """

    def __init__(
        self, max_velocity: np.ndarray, max_acceleration: np.ndarray, max_jerk: np.ndarray
    ) -> None:
        lib = load()
        if lib is None:
            raise RuntimeError(f"the compiled Ruckig is unavailable: {unavailable()}")
        limits = [
            np.ascontiguousarray(x, dtype=np.float64)
            for x in (max_velocity, max_acceleration, max_jerk)
        ]
        self.n = n = limits[0].size
        raw = lib.ak_planner_new(n, *map(_doubles, limits))
        if not raw:
            raise MemoryError("ak_planner_new failed")
        #: the calculator's handle
        self.handle = np.uint64(raw)
        self._plans: list[int] = []
        self._finalizer = weakref.finalize(self, _free, lib, raw, self._plans)

    def new_plan(self) -> np.uint64:
        """A new (empty) plan's handle, freed with this planner."""
        lib = load()
        assert lib is not None
        raw = lib.ak_plan_new(self.n)
        if not raw:
            raise MemoryError("ak_plan_new failed")
        self._plans.append(raw)
        return np.uint64(raw)


def _free(lib: ctypes.CDLL, planner: int, plans: list[int]) -> None:
    for plan in plans:
        lib.ak_plan_free(plan)
    lib.ak_planner_free(planner)


@njit(cache=True)
def calculate(  # pragma: no cover - compiled
    planner: np.uint64, plan: np.uint64, interface: int, state: np.ndarray, target: np.ndarray
) -> int:
    """Plan from ``state`` (3 x n: position, velocity, acceleration, C order) to rest at
    ``target`` (n) (``POSITION``) or to zero velocity (``VELOCITY``); Ruckig's result code
    (0: a plan; see the module's codes)."""
    address = state.ctypes.data
    row = np.uint64(state.shape[1] * 8)
    return _calculate(
        planner, plan, interface, address, address + row, address + 2 * row, target.ctypes.data
    )


@njit(cache=True)
def duration(plan: np.uint64) -> float:  # pragma: no cover - compiled
    """The plan's duration [s]."""
    return _duration(plan)


@njit(cache=True)
def state_at(  # pragma: no cover - compiled
    planner: np.uint64, plan: np.uint64, time: float, out: np.ndarray
) -> None:
    """The plan's position, velocity and acceleration at ``time`` [s] into ``out`` (3 x n)."""
    address = out.ctypes.data
    row = np.uint64(out.shape[1] * 8)
    _at_time(planner, plan, time, address, address + row, address + 2 * row)


@njit(cache=True)
def position_at(  # pragma: no cover - compiled
    planner: np.uint64, plan: np.uint64, time: float, out: np.ndarray
) -> None:
    """The plan's position at ``time`` [s] into ``out`` (n, contiguous)."""
    _at_time(planner, plan, time, out.ctypes.data, 0, 0)


@njit(cache=True)
def positions_every(  # pragma: no cover - compiled
    planner: np.uint64, plan: np.uint64, time: float, period: float, out: np.ndarray
) -> float:
    """The plan's positions at ``time + period``, ``+ 2 period``, ... into the rows of ``out``
    (k x n), the times accumulated as Ruckig's online update does (not ``time + i * period``);
    returns the last time."""
    for i in range(out.shape[0]):
        time += period
        _at_time(planner, plan, time, out[i].ctypes.data, 0, 0)
    return time


@njit(cache=True)
def positions_at(  # pragma: no cover - compiled
    planner: np.uint64, plan: np.uint64, times: np.ndarray, out: np.ndarray
) -> None:
    """The plan's positions at ``times`` [s] into the rows of ``out`` (k x n)."""
    for i in range(times.size):
        _at_time(planner, plan, times[i], out[i].ctypes.data, 0, 0)
