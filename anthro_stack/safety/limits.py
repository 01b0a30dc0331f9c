r"""Pure functions on joint-space limits: clamping, stopping distances and a rate limiter.

The rate limiter works on the *written stream* of positions :math:`q_k` at period ``dt`` and
its finite differences :math:`v_k = (q_k - q_{k-1})/dt`, :math:`a_k = (v_k - v_{k-1})/dt`,
:math:`j_k = (a_k - a_{k-1})/dt`. Per tick it picks the jerk :math:`u \in [-J, J]` of every
joint, so the jerk bound holds by construction, and accepts a candidate only if the next state
is *viable*: :math:`|a| \le A`, the velocity after bringing the acceleration back to zero
(:math:`v + a|a|/2J`) is within :math:`\pm V`, and a jerk-limited stop from it ends inside the
position limits. A viable state always has a viable successor (the braking one), so the stream
never breaks a limit - the idea of libfranka's ``limitRate``, with the look-ahead it needs to
hold jerk, acceleration, velocity and position bounds together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: Candidate jerks per joint, as fractions of J (symmetric, includes 0 and +-1).
_FRACTIONS = np.linspace(-1.0, 1.0, 41)


@dataclass(frozen=True)
class StreamLimits:
    """Bounds on the written command stream, per joint (shape (n,)).

    Attributes:
        lower, upper: position bounds [rad, m].
        max_velocity [rad/s], max_acceleration [rad/s^2], max_jerk [rad/s^3].
    """

    lower: np.ndarray
    upper: np.ndarray
    max_velocity: np.ndarray
    max_acceleration: np.ndarray
    max_jerk: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.lower)
        for name in ("upper", "max_velocity", "max_acceleration", "max_jerk"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"StreamLimits.{name} must have {n} entries")
        if not np.all(self.lower < self.upper):
            raise ValueError("StreamLimits.lower must be below upper")
        for name in ("max_velocity", "max_acceleration", "max_jerk"):
            if not np.all(np.asarray(getattr(self, name)) > 0):
                raise ValueError(f"StreamLimits.{name} must be > 0")
        # Plain-float copies for the per-tick scalar checks.
        for name, attr in (
            ("lower_list", "lower"),
            ("upper_list", "upper"),
            ("velocity_list", "max_velocity"),
            ("acceleration_list", "max_acceleration"),
            ("jerk_list", "max_jerk"),
        ):
            object.__setattr__(
                self, name, np.asarray(getattr(self, attr), dtype=float).ravel().tolist()
            )

        # Widest stop range from any state within the rate bounds: a joint farther than this
        # from both position bounds needs no stop-range check (the per-tick fast path).
        V, A, J = (
            np.asarray(x, dtype=float)
            for x in (self.max_velocity, self.max_acceleration, self.max_jerk)
        )
        worst = stopping_distance(V + A * A / (2 * J), A, A, J) + (2 * V + A * A / J) * 0.01
        object.__setattr__(self, "free_distance", worst)

    free_distance: np.ndarray = field(init=False, repr=False, compare=False)
    lower_list: list[float] = field(init=False, repr=False, compare=False)
    upper_list: list[float] = field(init=False, repr=False, compare=False)
    velocity_list: list[float] = field(init=False, repr=False, compare=False)
    acceleration_list: list[float] = field(init=False, repr=False, compare=False)
    jerk_list: list[float] = field(init=False, repr=False, compare=False)


def stopping_distance(
    speed: np.ndarray, accel_along: np.ndarray, A: np.ndarray, J: np.ndarray
) -> np.ndarray:
    """Distance of the shortest jerk-limited stop (velocity and acceleration both end at 0).

    Args:
        speed: |v| >= 0. accel_along: acceleration in the direction of motion, in [-A, A].
        A, J: acceleration and jerk limits.

    The stop: bring a positive acceleration to 0 (jerk -J), ramp the deceleration to a peak
    ``p <= A``, hold it, ramp back to 0 exactly as the velocity reaches 0. If the deceleration
    is already so strong that the velocity reaches 0 before it can be ramped out, the distance
    is the excursion until the velocity first hits 0. :func:`_stop_joint` is the scalar twin.
    """
    speed = np.asarray(speed, dtype=float)
    a = np.asarray(accel_along, dtype=float)
    pos = np.maximum(a, 0.0)
    t0 = pos / J
    d0 = speed * t0 + pos * t0 * t0 / 2.0 - J * t0**3 / 6.0
    s = speed + pos * pos / (2.0 * J)
    b = np.maximum(-a, 0.0)
    # Reversing case: v reaches 0 while ramping the deceleration b out.
    rev = s <= b * b / (2.0 * J)
    tr = (b - np.sqrt(np.maximum(b * b - 2.0 * J * s, 0.0))) / J
    d_rev = s * tr - b * tr * tr / 2.0 + J * tr**3 / 6.0
    # Regular case: peak deceleration p, then constant, then ramp out.
    p = np.minimum(A, np.sqrt((2.0 * J * s + b * b) / 2.0))
    p = np.maximum(p, b)
    t1 = (p - b) / J
    v1 = s - b * t1 - J * t1 * t1 / 2.0
    d1 = s * t1 - b * t1 * t1 / 2.0 - J * t1**3 / 6.0
    v2 = p * p / (2.0 * J)
    d2 = np.maximum(v1 * v1 - v2 * v2, 0.0) / (2.0 * p + 1e-300)
    t3 = p / J
    d3 = v2 * t3 - p * t3 * t3 / 2.0 + J * t3**3 / 6.0
    d = np.where(rev, d_rev, d1 + d2 + d3)
    return d0 + d


def _stop_joint(speed: float, a: float, A: float, J: float) -> float:
    """Scalar twin of :func:`stopping_distance` (plain floats, for the per-tick fast path)."""
    pos = a if a > 0.0 else 0.0
    t0 = pos / J
    d0 = speed * t0 + pos * t0 * t0 / 2.0 - J * t0**3 / 6.0
    s = speed + pos * pos / (2.0 * J)
    b = -a if a < 0.0 else 0.0
    if s <= b * b / (2.0 * J):
        tr = (b - math.sqrt(max(b * b - 2.0 * J * s, 0.0))) / J
        d = s * tr - b * tr * tr / 2.0 + J * tr**3 / 6.0
    else:
        p = max(min(A, math.sqrt((2.0 * J * s + b * b) / 2.0)), b)
        t1 = (p - b) / J
        v1 = s - b * t1 - J * t1 * t1 / 2.0
        d1 = s * t1 - b * t1 * t1 / 2.0 - J * t1**3 / 6.0
        v2 = p * p / (2.0 * J)
        d2 = max(v1 * v1 - v2 * v2, 0.0) / (2.0 * p + 1e-300)
        t3 = p / J
        d = d1 + d2 + v2 * t3 - p * t3 * t3 / 2.0 + J * t3**3 / 6.0
    return d0 + d


def stop_range(
    q: np.ndarray, v: np.ndarray, a: np.ndarray, A: np.ndarray, J: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest position a jerk-limited stop from (q, v, a) passes through.

    The direction of motion is that of v (of a, if v = 0). If the deceleration is too strong to
    be ramped out before v reaches 0, the stream reverses; that backward excursion (a stop
    from rest with the remaining acceleration c) counts too. Each excursion is widened by the
    discrete-time slack of its own motion (:func:`_allowance`), which goes to 0 with it, so
    the range changes continuously with the state.
    """
    sgn = np.where(v > 0, 1.0, np.where(v < 0, -1.0, np.sign(a)))
    speed = np.abs(v)
    along = a * sgn
    pos = np.maximum(along, 0.0)
    d_fwd = stopping_distance(speed, along, A, J)
    b = np.maximum(-along, 0.0)
    rev = b * b > 2.0 * J * speed
    c = np.sqrt(np.where(rev, b * b - 2.0 * J * speed, 0.0))
    d_back = np.where(rev, stopping_distance(np.zeros_like(speed), c, A, J), 0.0)
    moving = (speed > 0) | (along != 0)
    allow_fwd = np.where(moving, _allowance(speed + pos * pos / (2.0 * J), pos, J, dt), 0.0)
    allow_back = np.where(rev, _allowance(c * c / (2.0 * J), c, J, dt) - 2.0 * J * dt**3, 0.0)
    far = q + sgn * (d_fwd + allow_fwd)
    back = q + sgn * (d_fwd - d_back - allow_back)
    return np.minimum(np.minimum(far, back), q), np.maximum(np.maximum(far, back), q)


def _allowance(peak_speed: Any, accel: Any, J: Any, dt: float) -> Any:
    """Discrete-time slack of one excursion [rad or m]: a tick at its peak speed, a tick of its
    acceleration and two ticks of full jerk (works on floats and arrays alike)."""
    return peak_speed * dt + accel * dt * dt + 2.0 * J * dt**3


def _viable(
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    V: np.ndarray,
    A: np.ndarray,
    J: np.ndarray,
    dt: float,
    tol: float,
) -> np.ndarray:
    """Viability of candidate states (see the module docstring), elementwise."""
    ok = np.abs(a) <= A * (1 + tol)
    ok &= np.abs(v + a * np.abs(a) / (2.0 * J)) <= V * (1 + tol)
    ok &= np.abs(v) <= V * (1 + tol)
    low, high = stop_range(q, v, a, A, J, dt)
    ok &= (low >= lower) & (high <= upper) & (q >= lower) & (q <= upper)
    return ok


def _viable_joint(
    q: float,
    v: float,
    a: float,
    lo: float,
    hi: float,
    V: float,
    A: float,
    J: float,
    dt: float,
    tol: float,
) -> bool:
    """Scalar twin of :func:`_viable` for one joint (plain floats: ~20x cheaper than numpy
    on 8-element arrays, and this runs every control tick)."""
    if abs(a) > A * (1 + tol) or abs(v) > V * (1 + tol) or not lo <= q <= hi:
        return False
    if abs(v + a * abs(a) / (2.0 * J)) > V * (1 + tol):
        return False
    if v == 0.0 and a == 0.0:
        return True
    sgn = 1.0 if (v > 0.0 or (v == 0.0 and a > 0.0)) else -1.0
    speed = abs(v)
    along = a * sgn
    pos = along if along > 0.0 else 0.0
    d_fwd = _stop_joint(speed, along, A, J)
    far = q + sgn * (d_fwd + _allowance(speed + pos * pos / (2.0 * J), pos, J, dt))
    back = far
    b = -along if along < 0.0 else 0.0
    if b * b > 2.0 * J * speed:
        c = math.sqrt(b * b - 2.0 * J * speed)
        d_back = _stop_joint(0.0, c, A, J)
        allow_back = _allowance(c * c / (2.0 * J), c, J, dt) - 2.0 * J * dt**3
        back = q + sgn * (d_fwd - d_back - allow_back)
    low, high = min(far, back, q), max(far, back, q)
    return lo <= low and high <= hi


def limit_rate(
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    q_desired: np.ndarray | None,
    lim: StreamLimits,
    dt: float,
    tol: float = 1e-6,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Next (q, v, a) of the stream towards ``q_desired``, within every bound.

    Args:
        q, v, a: current stream state (finite differences), shape (n,).
        q_desired: where the caller wants the next position; ``None`` means stop (bring the
            velocity to zero, jerk-limited, then hold).
        lim: the bounds. dt: tick period [s]. tol: relative round-off slack.

    Returns:
        (q_next, v_next, a_next, modified): ``modified[i]`` is True where joint i did not get
        exactly ``q_desired[i]``.
    """
    J = lim.max_jerk
    if q_desired is not None:
        # The jerk that lands exactly on q_desired next tick, and the state it leads to.
        v1 = (q_desired - q) / dt
        a1 = (v1 - v) / dt
        u = (a1 - a) / dt
        ok_list = [
            abs(uj) <= Jj * (1 + tol) and _viable_joint(qj, vj, aj, lo, hi, Vj, Aj, Jj, dt, tol)
            for uj, qj, vj, aj, lo, hi, Vj, Aj, Jj in zip(
                u.tolist(),
                q_desired.tolist(),
                v1.tolist(),
                a1.tolist(),
                lim.lower_list,
                lim.upper_list,
                lim.velocity_list,
                lim.acceleration_list,
                lim.jerk_list,
                strict=True,
            )
        ]
        if all(ok_list):
            return q_desired.copy(), v1, a1, np.zeros(q.size, dtype=bool)
        ok = np.array(ok_list)
    else:
        ok = np.zeros(q.size, dtype=bool)
        u = np.zeros(q.size)
    # Candidate jerks for every joint; pick the viable one closest to the wish.
    U = J[:, None] * _FRACTIONS[None, :]
    A1 = a[:, None] + U * dt
    V1 = v[:, None] + A1 * dt
    Q1 = q[:, None] + V1 * dt
    n, m = U.shape
    shape = (n, m)
    lower_b, upper_b, V_b, A_b, J_b = (
        np.broadcast_to(np.asarray(x)[:, None], shape)
        for x in (lim.lower, lim.upper, lim.max_velocity, lim.max_acceleration, lim.max_jerk)
    )
    feasible = _viable(Q1, V1, A1, lower_b, upper_b, V_b, A_b, J_b, dt, tol)
    if q_desired is None:
        # Stop: drive the velocity reached after zeroing the acceleration to 0.
        cost = np.abs(V1 + A1 * np.abs(A1) / (2.0 * J[:, None])) + 1e-3 * np.abs(A1) * dt
    else:
        cost = np.abs(U - u[:, None])
    cost = np.where(feasible, cost, np.inf)
    best = np.argmin(cost, axis=1)
    none = ~feasible.any(axis=1)
    if none.any():
        # Should not happen from a viable state; as a last resort take the candidate whose
        # stop range breaks the position bounds least (rate bounds hold by construction).
        low, high = stop_range(Q1, V1, A1, A_b, J_b, dt)
        excess = np.maximum(lower_b - low, 0.0) + np.maximum(high - upper_b, 0.0)
        best = np.where(none, np.argmin(excess, axis=1), best)
    q_next = Q1[np.arange(n), best]
    if q_desired is not None:
        q_next = np.where(ok, q_desired, q_next)
    # The state is the finite differences of what is actually written.
    v_next = (q_next - q) / dt
    a_next = (v_next - v) / dt
    return q_next, v_next, a_next, ~ok


def clamp_box(x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, bool]:
    """Clamp ``x`` into [lower, upper]; returns (clamped, whether anything changed)."""
    y = np.minimum(np.maximum(x, lower), upper)
    return y, bool(np.any(y != x))
