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

import collections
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
    return (a + np.pi) % (2 * np.pi) - np.pi


class ObjectSensor:
    """Frames of the cube for one episode.

    Args:
        model: the camera.
        read: returns the true cube state now.
        rng: the episode's generator (frame phase and noise).
        dt: the control tick [s] (frames are taken on ticks).
    """

    def __init__(
        self,
        model: CameraModel,
        read: Callable[[], CubeState],
        rng: np.random.Generator,
        dt: float,
    ) -> None:
        self.model, self.read, self.rng, self.dt = model, read, rng, dt
        self.exact = model.exact
        self.period = 1.0 / model.rate if model.rate > 0 else 0.0
        self.next_frame = float(rng.uniform(0.0, self.period)) if self.period else 0.0
        #: frames taken, not yet superseded: (time taken, state)
        self.frames: collections.deque[tuple[float, CubeState]] = collections.deque()
        self.delivered: list[tuple[float, CubeState]] = []
        self.record(0.0)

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
        if self.exact or (self.period and t + TICK_TOLERANCE < self.next_frame and self.frames):
            return  # no frame due (most ticks)
        self.frames.append((t, self._frame()))
        if self.period:
            while self.next_frame <= t + TICK_TOLERANCE:
                self.next_frame += self.period
        # frames older than the newest deliverable one are never needed again (the frames
        # only grow here, so pruning here alone keeps the deque short)
        while len(self.frames) > 2 and self.frames[1][0] <= t - self.model.delay + TICK_TOLERANCE:
            self.frames.popleft()

    __call__ = record  # (a target's after-tick hook, anthro_stack.targets.pybullet.TickHook)

    def next_due(self) -> float:
        """The earliest time [s] at which :meth:`record` takes a frame: a call at ``t`` with
        ``t + TICK_TOLERANCE < next_due()`` does nothing (-inf: every tick's may; inf: none)."""
        if self.exact:
            return math.inf
        if self.period and self.frames:
            return self.next_frame
        return -math.inf

    def estimate(self, t: float) -> CubeState:
        """The cube state the policy has at time ``t``: the newest frame at least ``delay``
        old (the first frame before any is that old)."""
        if self.exact:
            return self.read()
        ready = [f for f in self.frames if f[0] <= t - self.model.delay + TICK_TOLERANCE]
        taken, (pos, rpy, lin, ang) = ready[-1] if ready else self.frames[0]
        if self.period:
            # no velocity from a camera: the difference of the last two delivered frames
            if not self.delivered or self.delivered[-1][0] != taken:
                self.delivered = [*self.delivered[-1:], (taken, (pos, rpy, lin, ang))]
            if len(self.delivered) == 2:
                (t0, s0), (t1, s1) = self.delivered
                lin = (s1[0] - s0[0]) / (t1 - t0)
                ang = _wrap(s1[1] - s0[1]) / (t1 - t0)
            else:
                lin, ang = np.zeros(3), np.zeros(3)
        return pos.copy(), rpy.copy(), lin.copy(), ang.copy()
