"""The cube estimate the policy sees: exact, or a camera that is noisy, slow and late.

A camera takes frames at ``rate`` Hz (the first at a random phase within one period), each
frame the true pose plus Gaussian noise, and hands a frame to the policy ``delay`` seconds after
it was taken. A camera measures no velocity: with a frame rate the cube's velocities are the
differences of the last two delivered frames. ``rate = 0`` samples every control tick (exact
velocities, still ``delay`` late); with no noise, no rate and no delay the estimate is the
true state, bit for bit. The same class serves the env and the CAN deployment.

Its frames live in one ring of arrays. Given the scene's compiled cube read
(:meth:`anthro_stack.sim.Scene.cube_reader`), the sensor also takes its frames in compiled
code (:meth:`ObjectSensor.stream_hook`: the PyBullet target's stream calls
:func:`~anthro_stack.targets.base.tick_hook` after each tick), on the same arrays and from
the same generator, so a frame is the same bit for bit whichever path takes it.

Units: m, rad, m/s, rad/s, s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit, typeof
from numba.extending import overload

from anthro_stack.bundle import Bundle, BundleType
from anthro_stack.sim import capi
from anthro_stack.sim.scene import quaternion_rpy
from anthro_stack.targets import base
from anthro_stack.targets.base import TICK_TOLERANCE

#: (position, roll-pitch-yaw, linear velocity, angular velocity)
CubeState = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class CameraModel:
    """Attributes: rate [Hz] (0: every tick), delay [s], position_noise_std [m],
    orientation_noise_std [rad]."""

    rate: float = 0.0
    delay: float = 0.0
    position_noise_std: float = 0.0
    orientation_noise_std: float = 0.0

    def __post_init__(self) -> None:
        for name in ("rate", "delay", "position_noise_std", "orientation_noise_std"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"CameraModel.{name} must be finite and >= 0, got {v}")

    @property
    def exact(self) -> bool:
        return self == CameraModel()


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles [rad] into [-pi, pi) (arrays; :func:`_wrap_angle` is the same for one)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


@njit(cache=True)
def _wrap_angle(a: float) -> float:  # pragma: no cover - compiled
    """:func:`_wrap` of one angle in compiled code (the same operations: the same number)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


#: a frame's row in the ring: the time it was taken [s], then position, roll-pitch-yaw,
#: linear and angular velocity (3 each)
ROW = 13


class _CameraData(NamedTuple):
    """The sensor's state for compiled code (:func:`_tick_hook`): its own arrays, which its
    Python methods read and write too, and the scene's cube read."""

    frames: np.ndarray  # (capacity, ROW): the ring of frames not yet superseded
    at: np.ndarray  # int64 (2): the oldest frame's row, how many
    delivered: np.ndarray  # (2, ROW): the last two frames delivered, the newest last
    delivered_count: np.ndarray  # int64 (1,): how many of them there are (0-2)
    next_frame: np.ndarray  # (1,): when the next frame is due [s]
    period: float  # [s] (0: every tick)
    delay: float  # [s]
    position_noise_std: float  # [m]
    orientation_noise_std: float  # [rad]
    rng: np.random.Generator  # the episode's (numba draws what NumPy would, bit for bit)
    handle: np.uint64  # capi.read_base_state's: the C-API client, the cube, the reply slots
    cube: int
    slots: np.ndarray


@njit(cache=True)
def _prune(  # pragma: no cover - compiled
    frames: np.ndarray, at: np.ndarray, t: float, delay: float
) -> None:
    """Drop the frames older than the newest deliverable one at ``t`` (never the last two):
    :meth:`ObjectSensor.record`'s pruning, on the ring."""
    first, count = at[0], at[1]
    size = frames.shape[0]
    while count > 2 and frames[(first + 1) % size, 0] <= t - delay + TICK_TOLERANCE:
        first, count = (first + 1) % size, count - 1
    at[0], at[1] = first, count


@njit(cache=True)
def estimate_into(  # pragma: no cover - compiled
    frames: np.ndarray,
    at: np.ndarray,
    delivered: np.ndarray,
    delivered_count: np.ndarray,
    period: float,
    delay: float,
    t: float,
    out: np.ndarray,
) -> None:
    """:meth:`ObjectSensor.estimate` on the sensor's arrays, into ``out`` (4 x 3: position,
    roll-pitch-yaw, linear and angular velocity): the newest frame at least ``delay`` old (the
    first before any is), with a frame rate the velocities the differences of the last two
    delivered frames (zero until there are two)."""
    size = frames.shape[0]
    first, count = at[0], at[1]
    chosen = first
    for k in range(count):
        row = (first + k) % size
        if frames[row, 0] <= t - delay + TICK_TOLERANCE:
            chosen = row
    r = frames[chosen]
    for i in range(3):
        out[0, i], out[1, i], out[2, i], out[3, i] = r[1 + i], r[4 + i], r[7 + i], r[10 + i]
    if period > 0.0:
        n = delivered_count[0]
        if n == 0 or delivered[n - 1, 0] != r[0]:
            if n == 2:
                delivered[0] = delivered[1]
                n = 1
            delivered[n] = r
            n += 1
            delivered_count[0] = n
        if n == 2:
            dt = delivered[1, 0] - delivered[0, 0]
            for i in range(3):
                out[2, i] = (delivered[1, 1 + i] - delivered[0, 1 + i]) / dt
                out[3, i] = _wrap_angle(delivered[1, 4 + i] - delivered[0, 4 + i]) / dt
        else:
            for i in range(3):
                out[2, i] = 0.0
                out[3, i] = 0.0


def _is_camera_data(hook: object) -> bool:
    """Whether numba type ``hook`` is that of :meth:`ObjectSensor.stream_hook`'s bundle."""
    return (
        isinstance(hook, BundleType)
        and getattr(hook.field_dict["values"], "instance_class", None) is _CameraData
    )


@overload(base.tick_hook)
def _tick_hook(hook, t):
    if not _is_camera_data(hook):
        return None

    def record(hook, t):
        # ObjectSensor.record: a frame where one is due (the true cube as Scene.cube_state and
        # Scene.euler give it, its noise drawn as _frame draws it), the next due time, pruning
        c = hook.values
        first, count = c.at[0], c.at[1]
        if c.period > 0.0 and t + TICK_TOLERANCE < c.next_frame[0] and count > 0:
            return True
        pos, quat, lin, ang = np.empty(3), np.empty(4), np.empty(3), np.empty(3)
        rpy = np.empty(3)
        if not capi.read_base_state(c.handle, c.cube, c.slots, pos, quat, lin, ang):
            return False
        quaternion_rpy(quat, rpy)
        if c.position_noise_std > 0.0:
            for i in range(3):
                pos[i] = pos[i] + c.rng.normal(0.0, c.position_noise_std)
        if c.orientation_noise_std > 0.0:
            for i in range(3):
                rpy[i] = _wrap_angle(rpy[i] + c.rng.normal(0.0, c.orientation_noise_std))
        row = c.frames[(first + count) % c.frames.shape[0]]
        row[0] = t
        for i in range(3):
            row[1 + i], row[4 + i], row[7 + i], row[10 + i] = pos[i], rpy[i], lin[i], ang[i]
        c.at[1] = count + 1
        if c.period > 0.0:
            while c.next_frame[0] <= t + TICK_TOLERANCE:
                c.next_frame[0] += c.period
        _prune(c.frames, c.at, t, c.delay)
        return True

    return record


@overload(base.tick_hook_ready)
def _tick_hook_ready(hook):
    if not _is_camera_data(hook):
        return None
    # room for the frame the next tick may take
    return lambda hook: hook.values.at[1] < hook.values.frames.shape[0]


class ObjectSensor:
    """Frames of the cube for one episode.

    Args:
        model: the camera.
        read: returns the true cube state now.
        rng: the episode's generator (frame phase and noise).
        dt: the control tick [s] (frames are taken on ticks).
        reader: the scene's compiled cube read (:meth:`anthro_stack.sim.Scene.cube_reader`),
            the same state as ``read`` returns; where given, :meth:`stream_hook` offers the
            frames to compiled code.
    """

    def __init__(
        self,
        model: CameraModel,
        read: Callable[[], CubeState],
        rng: np.random.Generator,
        dt: float,
        reader: tuple[np.uint64, int, np.ndarray] | None = None,
    ) -> None:
        self.model, self.read, self.rng, self.dt = model, read, rng, dt
        self.reader = reader
        self.exact = model.exact
        self.period = 1.0 / model.rate if model.rate > 0 else 0.0
        self._next = np.array([float(rng.uniform(0.0, self.period)) if self.period else 0.0])
        # The frames taken, not yet superseded, oldest first: a ring of rows (ROW) and (its
        # oldest row, how many). At most one frame a tick, and the PyBullet target's ticks are
        # at least half a period (its jitter is clipped to 50 %): the frames of one delay and
        # the two kept before them fit; a host's faster ticks grow it (record).
        capacity = math.ceil(model.delay / (0.5 * dt)) + 4
        self._frames = np.zeros((capacity, ROW))
        self._at = np.zeros(2, dtype=np.int64)
        self._hook: Bundle | None = None
        self._delivered = np.zeros((2, ROW))
        self._delivered_count = np.zeros(1, dtype=np.int64)
        self.record(0.0)  # (which compiles or loads _prune now)
        if not self.exact:  # (estimate_into's too: now, not in a host loop's tick)
            args = (self._frames, self._at, self._delivered, self._delivered_count, 0.0, 0.0,
                    0.0, np.empty((4, 3)))  # fmt: skip
            signature = tuple(typeof(x) for x in args)
            if signature not in estimate_into.overloads:
                estimate_into.compile(signature)

    @property
    def next_frame(self) -> float:
        """When the next frame is due [s] (with a frame rate)."""
        return float(self._next[0])

    @property
    def frames(self) -> list[tuple[float, CubeState]]:
        """The frames taken and not yet superseded, oldest first: (time taken, state)."""
        first, count = int(self._at[0]), int(self._at[1])
        rows = [self._frames[(first + k) % len(self._frames)] for k in range(count)]
        return [(float(r[0]), (r[1:4].copy(), r[4:7].copy(), r[7:10].copy(), r[10:13].copy()))
                for r in rows]  # fmt: skip

    def _frame(self) -> CubeState:
        pos, rpy, lin, ang = self.read()
        m = self.model
        if m.position_noise_std > 0:
            pos = pos + self.rng.normal(0.0, m.position_noise_std, 3)
        if m.orientation_noise_std > 0:
            rpy = _wrap(rpy + self.rng.normal(0.0, m.orientation_noise_std, 3))
        return pos, rpy, lin, ang

    def record(self, t: float) -> None:
        """Called after every control tick at time ``t`` [s]: takes a frame when one is due
        (:meth:`next_due`)."""
        at = self._at
        if self.exact or (self.period and t + TICK_TOLERANCE < self._next[0] and at[1]):
            return  # no frame due (most ticks)
        if at[1] == len(self._frames):
            self._grow()
        pos, rpy, lin, ang = self._frame()
        row = self._frames[(at[0] + at[1]) % len(self._frames)]
        row[0] = t
        row[1:4], row[4:7], row[7:10], row[10:13] = pos, rpy, lin, ang
        at[1] += 1
        if self.period:
            while self._next[0] <= t + TICK_TOLERANCE:
                self._next[0] += self.period
        # frames older than the newest deliverable one are never needed again (the frames
        # only grow here, so pruning here alone keeps the ring short)
        _prune(self._frames, at, t, self.model.delay)

    __call__ = record  # (a target's after-tick hook, anthro_stack.targets.pybullet.TickHook)

    def _grow(self) -> None:
        """Twice the ring, its frames in order from row 0 (a new compiled form follows)."""
        first, count, size = int(self._at[0]), int(self._at[1]), len(self._frames)
        rows = self._frames[(first + np.arange(count)) % size]
        self._frames = np.zeros((2 * size, ROW))
        self._frames[:count] = rows
        self._at[:] = (0, count)
        self._hook = None

    def next_due(self) -> float:
        """The earliest time [s] at which :meth:`record` takes a frame: a call at ``t`` with
        ``t + TICK_TOLERANCE < next_due()`` does nothing (-inf: every tick's may; inf: none)."""
        if self.exact:
            return math.inf
        if self.period and self._at[1]:
            return float(self._next[0])
        return -math.inf

    def stream_hook(self) -> Bundle | None:
        """:meth:`record` for compiled code (:func:`~anthro_stack.targets.base.tick_hook` on
        this bundle; the same arrays, generator and frames), where the sensor has the scene's
        compiled cube read; None otherwise. A new bundle after the ring grew."""
        if self.exact or self.reader is None:
            return None
        if self._hook is None:
            m = self.model
            self._hook = Bundle(_CameraData(
                self._frames, self._at, self._delivered, self._delivered_count, self._next,
                self.period, m.delay,
                m.position_noise_std, m.orientation_noise_std, self.rng, *self.reader,
            ))  # fmt: skip
        return self._hook

    def estimate(self, t: float) -> CubeState:
        """The cube state the policy has at time ``t``: the newest frame at least ``delay``
        old (the first frame before any is that old); with a frame rate, no velocity from a
        camera: the differences of the last two delivered frames (:func:`estimate_into`)."""
        if self.exact:
            return self.read()
        out = np.empty((4, 3))
        estimate_into(
            self._frames, self._at, self._delivered, self._delivered_count, self.period,
            self.model.delay, t, out,
        )  # fmt: skip
        return out[0], out[1], out[2], out[3]
