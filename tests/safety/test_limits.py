"""The rate limiter keeps any stream within position, velocity, acceleration and jerk bounds."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from anthro_stack.safety.limits import (
    StreamLimits,
    StreamState,
    limit_rate,
    stop_distance,
    stop_range,
)

DT = 1.0 / 240.0
LIM = StreamLimits(
    lower=np.array([-1.0, 0.0]),
    upper=np.array([1.0, 0.08]),
    max_velocity=np.array([2.4, 0.12]),
    max_acceleration=np.array([9.6, 0.48]),
    max_jerk=np.array([96.0, 4.8]),
)
TOL = 1e-6


def check_stream(Q: np.ndarray, lim: StreamLimits, dt: float) -> None:
    """Finite differences of a written position stream (rows = ticks) against the bounds."""
    slack = 1 + 1e-5
    assert np.all(Q >= lim.lower - 1e-12) and np.all(Q <= lim.upper + 1e-12)
    V = np.diff(Q, axis=0) / dt
    A = np.diff(V, axis=0) / dt
    Jk = np.diff(A, axis=0) / dt
    assert np.all(np.abs(V) <= lim.max_velocity * slack), np.abs(V).max(axis=0)
    assert np.all(np.abs(A) <= lim.max_acceleration * slack), np.abs(A).max(axis=0)
    assert np.all(np.abs(Jk) <= lim.max_jerk * slack), np.abs(Jk).max(axis=0)


wishes = st.lists(
    st.tuples(
        st.one_of(st.floats(-5, 5), st.sampled_from([1e9, -1e9, 0.999, -0.999])),
        st.one_of(st.floats(-1, 1), st.sampled_from([0.0, 0.08, 1e9])),
        st.integers(1, 40),
    ),
    min_size=1,
    max_size=12,
)


@settings(max_examples=150, deadline=None)
@given(start=st.tuples(st.floats(-1, 1), st.floats(0, 0.08)), wishes=wishes)
def test_any_wish_sequence_stays_within_bounds(start, wishes):
    q = np.array(start, dtype=float)
    v = np.zeros(2)
    a = np.zeros(2)
    stream = [q.copy(), q.copy(), q.copy()]  # at rest before the start
    for w0, w1, hold in wishes:
        wish = np.array([w0, w1])
        for _ in range(hold):
            (q, v, a), _ = limit_rate(StreamState(q, v, a), wish, LIM, DT)
            stream.append(q.copy())
    check_stream(np.array(stream), LIM, DT)


@settings(max_examples=60, deadline=None)
@given(v0=st.floats(-2.4, 2.4), q0=st.floats(-0.5, 0.5))
def test_stop_brings_the_stream_to_rest(v0, q0):
    q, v, a = np.array([q0, 0.04]), np.array([v0, 0.0]), np.zeros(2)
    # run towards a far wish to build up a moving, viable state first
    for _ in range(30):
        far = np.array([np.sign(v0) * 5.0, 0.04])
        (q, v, a), _ = limit_rate(StreamState(q, v, a), far, LIM, DT)
    stream = [q.copy()]
    for _ in range(240):
        (q, v, a), _ = limit_rate(StreamState(q, v, a), None, LIM, DT)
        stream.append(q.copy())
    assert np.abs(v).max() < 1e-3 and np.abs(a).max() < 0.5
    assert np.all(np.array(stream) >= LIM.lower) and np.all(np.array(stream) <= LIM.upper)


def test_stop_range_contains_the_position_and_follows_the_motion(rng):
    A, J = 9.6, 96.0
    for _ in range(200):
        q, v, a = rng.uniform(-1, 1), rng.uniform(-2.4, 2.4), rng.uniform(-A, A)
        low, high = stop_range(q, v, a, A, J, DT)
        assert low <= q <= high
        if v > 0:
            assert high - q >= stop_distance(v, a, A, J)
        if v < 0:
            assert q - low >= stop_distance(-v, -a, A, J)
    assert stop_range(0.3, 0.0, 0.0, A, J, DT) == (0.3, 0.3)


def test_stopping_distance_bounds_a_simulated_stop(rng):
    """Simulate the jerk-limited stop in fine steps; the bound must not be exceeded."""
    A, J, h = 9.6, 96.0, 1e-5
    for _ in range(20):
        speed, acc = rng.uniform(0, 2.4), rng.uniform(-A, A)
        bound = stop_distance(speed, acc, A, J)
        x, v, a = 0.0, speed, acc
        while v > 0 or (a < 0 and v > -1e-9):
            # decelerate as hard as the limits allow, ramping out when needed
            ramp_out = a * a / (2 * J) >= v if a < 0 else False
            j = J if ramp_out else -J
            a = float(np.clip(a + j * h, -A, A))
            v += a * h
            x += v * h
            if v <= 0:
                break
        assert x <= bound + 1e-4


def test_a_ruckig_stream_with_the_same_limits_passes_untouched():
    from anthro_stack.control.trajectory import OnlineTrajectory

    # The planner keeps 5 % headroom below the guard's bounds, as the command layer does.
    f = 0.95
    traj = OnlineTrajectory(DT, f * LIM.max_velocity, f * LIM.max_acceleration, f * LIM.max_jerk)
    q, v, a = np.array([0.0, 0.04]), np.zeros(2), np.zeros(2)
    traj.reset(q)
    modified = 0
    for goal in ([0.6, 0.07], [-0.5, 0.01], [0.2, 0.05]):
        traj.set_target(np.array(goal))
        for _ in range(200):
            wish, _, _ = traj.step()
            (q, v, a), m = limit_rate(StreamState(q, v, a), wish, LIM, DT)
            modified += int(m)
    assert modified == 0
    np.testing.assert_allclose(q, [0.2, 0.05], atol=1e-9)
