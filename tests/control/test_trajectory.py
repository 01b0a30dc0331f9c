"""Ruckig wrapper: reaches targets within limits; stop is jerk-limited; bad input raises."""

from __future__ import annotations

import numpy as np
import pytest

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
