"""The online trajectory: reaches targets within limits; stop is jerk-limited; bad input raises;
the preview the clearance step checks is the motion that runs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anthro_stack.control.trajectory import OnlineTrajectory, TrajectoryError

DT = 1.0 / 240.0
V, A, J = np.array([2.0, 0.1]), np.array([8.0, 0.4]), np.array([80.0, 4.0])


def test_reaches_target_within_limits():
    traj = OnlineTrajectory(DT, V, A, J)
    traj.reset(np.array([0.0, 0.02]))
    traj.set_target(np.array([1.0, 0.07]))
    samples = [traj.step() for _ in range(480)]
    q = np.array([s[0] for s in samples])
    v = np.array([s[1] for s in samples])
    a = np.array([s[2] for s in samples])
    np.testing.assert_allclose(q[-1], [1.0, 0.07], atol=1e-9)
    assert np.all(np.abs(v) <= V + 1e-9) and np.all(np.abs(a) <= A + 1e-9)


def test_stop_decelerates_to_rest():
    traj = OnlineTrajectory(DT, V, A, J)
    traj.reset(np.zeros(2))
    traj.set_target(np.array([2.0, 0.08]))
    for _ in range(60):
        traj.step()
    traj.stop()
    for _ in range(240):
        _, v, a = traj.step()
    assert np.abs(v).max() < 1e-9 and np.abs(a).max() < 1e-9


def test_invalid_input_raises_trajectory_error():
    traj = OnlineTrajectory(DT, V, A, J)
    traj.reset(np.array([0.0, np.nan]))
    traj.set_target(np.array([1.0, 0.0]))
    with pytest.raises(TrajectoryError):
        traj.step()


_joint = st.floats(-1.5, 1.5)
_q = st.tuples(_joint, st.floats(0.0, 0.08)).map(list)


@settings(max_examples=60, deadline=None)
@given(q=_q, start=_q, v0=st.floats(-1.5, 1.5))
def test_the_checked_preview_is_the_motion_the_online_update_runs(q, start, v0):
    """The clearance step checks :meth:`preview`'s samples; the ticks that follow
    ``set_target`` to the same position pass through those samples (every 6th tick is one
    sample at a 0.025 s step) and end at the target: what was checked is what runs."""
    traj = OnlineTrajectory(DT, V, A, J)
    traj.reset(np.array(start), np.array([v0, 0.0]))
    step = 6 * DT
    try:
        plan = traj.preview(np.array(q), step)
    except TrajectoryError:
        return
    traj.set_target(np.array(q))
    ticks = np.array([traj.step_position() for _ in range(6 * len(plan) + 6)])
    np.testing.assert_allclose(ticks[5 : 6 * (len(plan) - 1) : 6], plan[:-1], atol=1e-9)
    np.testing.assert_allclose(ticks[-1], q, atol=1e-7)
    np.testing.assert_allclose(plan[-1], q, atol=1e-7)


@settings(max_examples=40, deadline=None)
@given(q=_q, start=_q, stride=st.integers(1, 12))
def test_the_plan_check_passes_hold_every_preview_sample_once(q, start, stride):
    """The two passes of a plan check sample exactly the preview's positions, each once: every
    ``stride``-th and the end first."""
    traj = OnlineTrajectory(DT, V, A, J)
    traj.reset(np.array(start), np.array([0.5, 0.0]))
    whole = traj.preview(np.array(q), 0.025)
    passes = list(traj.preview_passes(np.array(q), 0.025, stride))
    first = [*range(stride - 1, len(whole) - 1, stride), len(whole) - 1]
    assert passes[0].tolist() == whole[first].tolist()
    rest = [i for i in range(len(whole)) if i not in first]
    assert (passes[1].tolist() if len(passes) > 1 else []) == whole[rest].tolist()
