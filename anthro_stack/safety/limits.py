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
from typing import Any, NamedTuple

import numpy as np
from numba import njit, types
from numba.experimental import structref

#: Candidate jerks per joint, as fractions of J (symmetric, includes 0 and +-1).
FRACTIONS = np.linspace(-1.0, 1.0, 41)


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
        for name in ("lower", "upper", "max_velocity", "max_acceleration", "max_jerk"):
            value = np.ascontiguousarray(getattr(self, name), dtype=np.float64).ravel()
            if value.shape != (n,):
                raise ValueError(f"StreamLimits.{name} must have {n} entries")
            if not np.isfinite(value).all():
                raise ValueError(f"StreamLimits.{name} must be finite")
            object.__setattr__(self, name, value)
        if not np.all(self.lower < self.upper):
            raise ValueError("StreamLimits.lower must be below upper")
        for name in ("max_velocity", "max_acceleration", "max_jerk"):
            if not np.all(getattr(self, name) > 0):
                raise ValueError(f"StreamLimits.{name} must be > 0")
        packed = np.stack(
            [self.lower, self.upper, self.max_velocity, self.max_acceleration, self.max_jerk]
        )
        packed.setflags(write=False)
        object.__setattr__(self, "packed", packed)

    #: rows lower, upper, max_velocity, max_acceleration, max_jerk as one (5, n) array (the
    #: compiled limiter's :attr:`Limiter.packed`)
    packed: np.ndarray = field(init=False, repr=False, compare=False)

    def limiter(self, dt: float, tol: float = 1e-6) -> Limiter:
        """The rate limiter's model for these bounds at tick period ``dt`` [s]."""
        return Limiter(self.packed, FRACTIONS, float(dt), float(tol))


class Limiter(NamedTuple):
    """The rate limiter's model (:func:`limit_rate_kernel`).

    Attributes:
        packed: (5, n) rows lower, upper, max_velocity, max_acceleration, max_jerk.
        fractions: the candidate jerks as fractions of the jerk bound (:data:`FRACTIONS`).
        dt: tick period [s]. tol: relative round-off slack.
    """

    packed: np.ndarray
    fractions: np.ndarray
    dt: float
    tol: float


class StreamState(NamedTuple):
    """The written stream's state: position and its finite-difference velocity and
    acceleration, shape (n,) each."""

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray


# The per-tick kernels below are compiled with numba (plain float loops over the joints): the
# guard runs them every control tick, where numpy's per-call overhead on 8-element arrays
# would cost ~100 us a tick. ``cache=True`` keeps the machine code next to this file.


@njit(cache=True)
def stop_distance(speed: float, a: float, A: float, J: float) -> float:
    """Distance of the shortest jerk-limited stop (velocity and acceleration both end at 0).

    Args:
        speed: |v| >= 0. a: acceleration in the direction of motion, in [-A, A].
        A, J: acceleration and jerk limits.

    The stop: bring a positive acceleration to 0 (jerk -J), ramp the deceleration to a peak
    ``p <= A``, hold it, ramp back to 0 exactly as the velocity reaches 0. If the deceleration
    is already so strong that the velocity reaches 0 before it can be ramped out, the distance
    is the excursion until the velocity first hits 0.
    """
    pos = a if a > 0.0 else 0.0
    t0 = pos / J
    d0 = speed * t0 + pos * t0 * t0 / 2.0 - J * t0**3 / 6.0
    s = speed + pos * pos / (2.0 * J)
    b = -a if a < 0.0 else 0.0
    if s <= b * b / (2.0 * J):
        # Reversing case: v reaches 0 while ramping the deceleration b out.
        tr = (b - math.sqrt(max(b * b - 2.0 * J * s, 0.0))) / J
        d = s * tr - b * tr * tr / 2.0 + J * tr**3 / 6.0
    else:
        # Regular case: peak deceleration p, then constant, then ramp out.
        p = max(min(A, math.sqrt((2.0 * J * s + b * b) / 2.0)), b)
        t1 = (p - b) / J
        v1 = s - b * t1 - J * t1 * t1 / 2.0
        d1 = s * t1 - b * t1 * t1 / 2.0 - J * t1**3 / 6.0
        v2 = p * p / (2.0 * J)
        d2 = max(v1 * v1 - v2 * v2, 0.0) / (2.0 * p + 1e-300)
        t3 = p / J
        d = d1 + d2 + v2 * t3 - p * t3 * t3 / 2.0 + J * t3**3 / 6.0
    return d0 + d


@njit(cache=True)
def _allowance(peak_speed: float, accel: float, J: float, dt: float) -> float:
    """Discrete-time slack of one excursion [rad or m]: a tick at its peak speed, a tick of its
    acceleration and two ticks of full jerk."""
    return peak_speed * dt + accel * dt * dt + 2.0 * J * dt**3


@njit(cache=True)
def stop_range(q: float, v: float, a: float, A: float, J: float, dt: float) -> tuple[float, float]:
    """Lowest and highest position a jerk-limited stop from (q, v, a) passes through.

    The direction of motion is that of v (of a, if v = 0). If the deceleration is too strong to
    be ramped out before v reaches 0, the stream reverses; that backward excursion (a stop
    from rest with the remaining acceleration c) counts too. Each excursion is widened by the
    discrete-time slack of its own motion (:func:`_allowance`), which goes to 0 with it, so
    the range changes continuously with the state.
    """
    if v == 0.0 and a == 0.0:
        return q, q
    sgn = 1.0 if (v > 0.0 or (v == 0.0 and a > 0.0)) else -1.0
    speed = abs(v)
    along = a * sgn
    pos = along if along > 0.0 else 0.0
    d_fwd = stop_distance(speed, along, A, J)
    far = q + sgn * (d_fwd + _allowance(speed + pos * pos / (2.0 * J), pos, J, dt))
    back = far
    b = -along if along < 0.0 else 0.0
    if b * b > 2.0 * J * speed:
        c = math.sqrt(b * b - 2.0 * J * speed)
        d_back = stop_distance(0.0, c, A, J)
        allow_back = _allowance(c * c / (2.0 * J), c, J, dt) - 2.0 * J * dt**3
        back = q + sgn * (d_fwd - d_back - allow_back)
    return min(far, back, q), max(far, back, q)


@njit(cache=True)
def _viable(q: float, v: float, a: float, lim: Limiter, i: int) -> bool:
    """Viability of joint ``i``'s state (see the module docstring)."""
    b = lim.packed
    lo, hi, V, A, J = b[0, i], b[1, i], b[2, i], b[3, i], b[4, i]
    tol = lim.tol
    if abs(a) > A * (1 + tol) or abs(v) > V * (1 + tol) or not lo <= q <= hi:
        return False
    if abs(v + a * abs(a) / (2.0 * J)) > V * (1 + tol):
        return False
    low, high = stop_range(q, v, a, A, J, lim.dt)
    return lo <= low and high <= hi


@njit(cache=True)
def limit_rate_kernel(
    state: StreamState, q_desired: np.ndarray, stop: bool, lim: Limiter
) -> tuple[StreamState, bool]:
    """The compiled core of :func:`limit_rate` on float64 arrays in C order: the next stream
    state towards ``q_desired`` (ignored with ``stop``: pass ``state.q``), and whether any
    joint did not get its wish."""
    q, v, a = state
    packed, fractions, dt, tol = lim
    n = q.size
    q_next = np.empty(n)
    any_modified = False
    for i in range(n):
        lo, hi, Ji = packed[0, i], packed[1, i], packed[4, i]
        Ai = packed[3, i]
        u = 0.0
        if not stop:
            # The jerk that lands exactly on the wish next tick, and the state it leads to.
            v1 = (q_desired[i] - q[i]) / dt
            a1 = (v1 - v[i]) / dt
            u = (a1 - a[i]) / dt
            if abs(u) <= Ji * (1 + tol) and _viable(q_desired[i], v1, a1, lim, i):
                q_next[i] = q_desired[i]
                continue
        any_modified = True
        # Candidate jerks: the viable one closest to the wish (or best for stopping).
        best_cost, best_q = np.inf, q[i]
        least_excess, fallback_q = np.inf, q[i]
        for k in range(fractions.size):
            U = Ji * fractions[k]
            A1 = a[i] + U * dt
            V1 = v[i] + A1 * dt
            Q1 = q[i] + V1 * dt
            if _viable(Q1, V1, A1, lim, i):
                if stop:
                    # Drive the velocity reached after zeroing the acceleration to 0.
                    cost = abs(V1 + A1 * abs(A1) / (2.0 * Ji)) + 1e-3 * abs(A1) * dt
                else:
                    cost = abs(U - u)
                if cost < best_cost:
                    best_cost, best_q = cost, Q1
            elif best_cost == np.inf:
                # Last resort, should not happen from a viable state: the candidate whose stop
                # range breaks the position bounds least (rate bounds hold by construction).
                low, high = stop_range(Q1, V1, A1, Ai, Ji, dt)
                excess = max(lo - low, 0.0) + max(high - hi, 0.0)
                if excess < least_excess:
                    least_excess, fallback_q = excess, Q1
        q_next[i] = best_q if best_cost < np.inf else fallback_q
    # The state is the finite differences of what is actually written.
    v_next = (q_next - q) / dt
    a_next = (v_next - v) / dt
    return StreamState(q_next, v_next, a_next), any_modified


@njit(cache=True)
def all_finite(x: np.ndarray, y: np.ndarray) -> bool:
    """True if every entry of both arrays is finite (one compiled pass, no temporaries)."""
    for i in range(x.size):
        if not math.isfinite(x[i]):
            return False
    for i in range(y.size):
        if not math.isfinite(y[i]):
            return False
    return True


@njit(cache=True)
def check_feedback(q_measured: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> int:
    """Plausibility of one measured state in one compiled pass: -1 if ``lower <= q_measured
    <= upper`` for every joint, else the index of the first joint outside (its measurement
    cannot be true)."""
    for j in range(q_measured.size):
        if q_measured[j] < lower[j] or q_measured[j] > upper[j]:
            return j
    return -1


@njit(cache=True)
def check_tracking(q_measured: np.ndarray, q_commanded: np.ndarray, max_error: np.ndarray) -> int:
    """The following-error check in one compiled pass: -1 if ``|q_measured - q_commanded| <=
    max_error`` for every joint, else the index of the first joint further off."""
    for j in range(q_measured.size):
        if abs(q_measured[j] - q_commanded[j]) > max_error[j]:
            return j
    return -1


#: :func:`guard_kernel`'s feedback verdicts (the second result; the third names the joint)
FEEDBACK_OK, FEEDBACK_NOT_FINITE, FEEDBACK_IMPLAUSIBLE, FEEDBACK_TRACKING = 0, 1, 2, 3


@njit(cache=True)
def feedback_verdict(
    q: np.ndarray,
    measured_q: np.ndarray,
    measured_v: np.ndarray,
    plausible_lower: np.ndarray,
    plausible_upper: np.ndarray,
    max_tracking_error: np.ndarray,
) -> tuple[int, int]:
    """Can a measured state be true, and does it follow the stream? In order: finite
    (``measured_q`` and ``measured_v``), inside ``plausible_lower..upper``
    (:func:`check_feedback`), within ``max_tracking_error`` of the stream's last position ``q``
    (:func:`check_tracking`). Returns (verdict, joint): one of the ``FEEDBACK_*`` codes and the
    first joint it concerns (-1 if none)."""
    if not all_finite(measured_q, measured_v):
        return FEEDBACK_NOT_FINITE, -1
    joint = check_feedback(measured_q, plausible_lower, plausible_upper)
    if joint >= 0:
        return FEEDBACK_IMPLAUSIBLE, joint
    joint = check_tracking(measured_q, q, max_tracking_error)
    if joint >= 0:
        return FEEDBACK_TRACKING, joint
    return FEEDBACK_OK, -1


@structref.register
class _GuardModelType(types.StructRef):
    def preprocess_fields(self, fields: Any) -> tuple[tuple[str, Any], ...]:
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class GuardModel(structref.StructRefProxy):
    """The guard's per-tick model (:func:`guard_kernel`), a numba structref: one object to
    hand to the kernel every tick (numba types a NamedTuple of arrays element by element on
    every call).

    Attributes:
        limiter: the rate limiter's model.
        plausible_lower, plausible_upper: where a measured position can be (n,).
        max_tracking_error: the largest |measured - commanded| per joint before the
            collision reflex (n,).
        rate_limit: False only for the paper's raw path (position bounds alone).
    """

    # (the fields, as define_proxy below makes them: read-only properties)
    limiter: Limiter
    plausible_lower: np.ndarray
    plausible_upper: np.ndarray
    max_tracking_error: np.ndarray
    rate_limit: bool

    def __new__(
        cls,
        limiter: Limiter,
        plausible_lower: np.ndarray,
        plausible_upper: np.ndarray,
        max_tracking_error: np.ndarray,
        rate_limit: bool,
    ) -> GuardModel:
        return structref.StructRefProxy.__new__(
            cls, limiter, plausible_lower, plausible_upper, max_tracking_error, rate_limit
        )


structref.define_proxy(
    GuardModel,
    _GuardModelType,
    ["limiter", "plausible_lower", "plausible_upper", "max_tracking_error", "rate_limit"],
)


class Feedback(NamedTuple):
    """A tick's measured state (n,) each, and whether to judge it (False: none was read)."""

    q: np.ndarray
    v: np.ndarray
    check: bool


class GuardStep(NamedTuple):
    """What :func:`guard_kernel` did: the next stream state, whether any joint missed its
    wish (always, for a stop), the feedback verdict and its joint (-1 if none), whether the
    wish was refused."""

    state: StreamState
    modified: bool
    verdict: int
    joint: int
    refused: bool


@njit(cache=True)
def guard_kernel(
    model: GuardModel, state: StreamState, feedback: Feedback, wish: np.ndarray, stop: bool
) -> GuardStep:
    """One safety-guard tick in one compiled call (per tick, numpy's call overhead would cost
    more than the work): with ``feedback.check``, the :func:`feedback_verdict` on the measured
    state (a verdict other than :data:`FEEDBACK_OK` stops the stream); else, unless ``stop``, a
    non-finite ``wish`` is refused (the stream stops for this tick); then
    :func:`limit_rate_kernel` towards the wish or to a stop. Without ``model.rate_limit`` (the
    paper's raw path, for comparisons only) the wish is only clipped to the position bounds,
    and a stop holds the last position."""
    q, v = state.q, state.v
    verdict, joint = FEEDBACK_OK, -1
    if feedback.check:
        verdict, joint = feedback_verdict(
            q, feedback.q, feedback.v, model.plausible_lower, model.plausible_upper,
            model.max_tracking_error,
        )  # fmt: skip
    refused = False
    if verdict != FEEDBACK_OK:
        stop = True
    elif not stop and not all_finite(wish, wish[:0]):
        refused, stop = True, True
    if model.rate_limit:
        nxt, modified = limit_rate_kernel(state, q if stop else wish, stop, model.limiter)
    else:
        packed, dt = model.limiter.packed, model.limiter.dt
        q1 = q.copy()
        modified = stop
        if not stop:
            for i in range(q.size):
                q1[i] = min(max(wish[i], packed[0, i]), packed[1, i])
                modified = modified or q1[i] != wish[i]
        v1 = (q1 - q) / dt
        nxt = StreamState(q1, v1, (v1 - v) / dt)
    return GuardStep(nxt, modified, verdict, joint, refused)


def limit_rate(
    state: StreamState, q_desired: np.ndarray | None, lim: StreamLimits, dt: float
) -> tuple[StreamState, bool]:
    """Next stream state towards ``q_desired``, within every bound.

    Args:
        state: current stream state (finite differences), shape (n,) each.
        q_desired: where the caller wants the next position; ``None`` means stop (bring the
            velocity to zero, jerk-limited, then hold).
        lim: the bounds. dt: tick period [s].

    Returns:
        (next state, modified): ``modified`` is True if any joint did not get exactly its
        ``q_desired`` entry (always, for a stop).
    """
    state = StreamState(*(np.ascontiguousarray(x, dtype=np.float64) for x in state))
    stop = q_desired is None
    wish = state.q if q_desired is None else np.ascontiguousarray(q_desired, dtype=np.float64)
    return limit_rate_kernel(state, wish, stop, lim.limiter(dt))
