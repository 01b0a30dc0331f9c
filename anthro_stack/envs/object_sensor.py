"""The cube estimate the policy sees: exact, or a camera that is noisy, slow and late.

A camera takes frames at ``rate`` Hz (the first at a random phase within one period), each
frame the true pose plus Gaussian noise, and hands a frame to the policy ``delay`` seconds after
it was taken. A camera measures no velocity: with a frame rate the cube's velocities are the
differences of the last two delivered frames. ``rate = 0`` samples every control tick (exact
velocities, still ``delay`` late); with no noise, no rate and no delay the estimate is the
true state, bit for bit. The same class serves the env and the CAN deployment.

Units: m, rad, m/s, rad/s, s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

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
    """Angles [rad] into [-pi, pi)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


class ObjectSensor:
    """Frames of the cube for one episode.

    Args:
        model: the camera.
        read: returns the true cube state now.
        rng: the episode's generator (frame phase and noise).
    """

    def __init__(
        self,
        model: CameraModel,
        read: Callable[[], CubeState],
        rng: np.random.Generator,
    ) -> None:
        self.model, self.read, self.rng = model, read, rng
        self.exact = model.exact
        self.period = 1.0 / model.rate if model.rate > 0 else 0.0
        #: when the next frame is due [s] (with a frame rate)
        self.next_frame = float(rng.uniform(0.0, self.period)) if self.period else 0.0
        # the frames taken and not yet superseded, oldest first: (time taken, state)
        self._frames: list[tuple[float, CubeState]] = []
        # the last two frames delivered by estimate, the newest last (with a frame rate)
        self._delivered: list[tuple[float, CubeState]] = []
        self.record(0.0)  # the first frame, at the episode's start

    @property
    def frames(self) -> list[tuple[float, CubeState]]:
        """The frames taken and not yet superseded, oldest first: (time taken, state)."""
        return [(t, (pos.copy(), rpy.copy(), lin.copy(), ang.copy()))
                for t, (pos, rpy, lin, ang) in self._frames]  # fmt: skip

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
        if t + TICK_TOLERANCE < self.next_due():
            return  # no frame due (most ticks)
        pos, rpy, lin, ang = (np.array(x, dtype=np.float64) for x in self._frame())
        self._frames.append((t, (pos, rpy, lin, ang)))
        if self.period:
            while self.next_frame <= t + TICK_TOLERANCE:
                self.next_frame += self.period
        # frames older than the newest deliverable one are never needed again (the frames
        # only grow here, so pruning here alone keeps the list short; the last two stay)
        frames, deliverable = self._frames, t - self.model.delay + TICK_TOLERANCE
        while len(frames) > 2 and frames[1][0] <= deliverable:
            del frames[0]

    __call__ = record  # (a target's after-tick hook, PyBulletTarget.after_tick)

    def next_due(self) -> float:
        """The earliest time [s] at which :meth:`record` takes a frame: a call at ``t`` with
        ``t + TICK_TOLERANCE < next_due()`` does nothing (-inf: every tick's may; inf: none)."""
        if self.exact:
            return math.inf
        if self.period and self._frames:
            return self.next_frame
        return -math.inf

    def estimate(self, t: float) -> CubeState:
        """The cube state the policy has at time ``t``: the newest frame at least ``delay``
        old (the first frame before any is that old); with a frame rate, no velocity from a
        camera: the differences of the last two delivered frames (zero until there are
        two)."""
        if self.exact:
            return self.read()
        chosen = self._frames[0]
        for frame in self._frames:
            if frame[0] <= t - self.model.delay + TICK_TOLERANCE:
                chosen = frame
        taken, (pos, rpy, lin, ang) = chosen
        if self.period:
            if not self._delivered or self._delivered[-1][0] != taken:
                self._delivered = [*self._delivered[-1:], chosen]
            if len(self._delivered) == 2:
                (t0, (p0, r0, _, _)), (t1, (p1, r1, _, _)) = self._delivered
                lin, ang = (p1 - p0) / (t1 - t0), _wrap(r1 - r0) / (t1 - t0)
            else:
                lin, ang = np.zeros(3), np.zeros(3)
        return pos.copy(), rpy.copy(), lin.copy(), ang.copy()
