"""The compiled plan check samples what the Python check samples and decides what it decides."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from anthro_stack.config import load_controller_config
from anthro_stack.control import ruckig_c
from anthro_stack.control.clearance import Clearance
from anthro_stack.control.path_check import pull_back
from anthro_stack.control.trajectory import OnlineTrajectory, check_times
from anthro_stack.robot import HOME_ARM

CFG = load_controller_config()
needs_compiled = pytest.mark.skipif(
    ruckig_c.load() is None, reason=f"no compiled Ruckig: {ruckig_c.unavailable()}"
)


@settings(max_examples=300, deadline=None)
@given(
    end=st.one_of(st.floats(0.0, 3.0), st.sampled_from([0.0, 0.025, 0.05, 0.075, 1.0])),
    step=st.sampled_from([0.025, 0.01, 0.1, 1.0 / 30.0]),
    stride=st.integers(1, 12),
)
def test_the_check_times_are_arange_and_the_end_in_two_passes(end, step, stride):
    """numpy.arange(step, end, step) and the end (the times the check has always sampled),
    every stride-th and the end first, exactly; the first pass's length with them."""
    times = [*np.arange(step, end, step).tolist(), end]
    first = [*range(stride - 1, len(times) - 1, stride), len(times) - 1]
    rest = [t for i, t in enumerate(times) if i not in set(first)]
    got, first_pass = check_times(end, step, stride)
    assert got.tolist() == [times[i] for i in first] + rest and first_pass == len(first)


@pytest.fixture(scope="module")
def kin():
    from anthro_stack.control.ik import ArmKinematics

    return ArmKinematics()


@needs_compiled
@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    dq=st.lists(st.floats(-0.5, 0.5), min_size=7, max_size=7),
    velocity=st.lists(st.floats(-0.5, 0.5), min_size=8, max_size=8),
    move=st.lists(st.floats(-0.3, 0.3), min_size=7, max_size=7),
    floor=st.floats(-0.05, 0.35),
    bisections=st.integers(0, 6),
)
def test_the_pull_back_is_the_python_bisection(kin, dq, velocity, move, floor, bisections):
    """From a moving state towards a target, against a floor anywhere from under the table to
    the arm's height: pull_back moves the target where the Python bisection over previews and
    Clearance.path_clear moves it, bit for bit, and keeps the plan to it."""
    config = dataclasses.replace(CFG.clearance, table_height=floor, min_height=0.0)
    clearance = Clearance(kin.chain, config)
    start = np.array([*(np.array(HOME_ARM) + dq), 0.005])
    previous = start + 0.5 * np.r_[np.array(move), 0.0]
    target = start + np.r_[np.array(move), 0.0]
    v = 0.2 * np.array(velocity)
    limits = (np.full(8, 1.0), np.full(8, 4.0), np.full(8, 40.0))
    step, stride = config.path_step, 4

    ref = OnlineTrajectory(1 / 240, *limits, compiled=False)
    ref.reset(start, v)
    lowest = clearance.min_height(start[:7], start[7])

    def clear(q):
        try:
            passes = ref.preview_passes(q, step, stride)
        except Exception:
            return False
        return all(clearance.path_clear(p, lowest) for p in passes)

    want, moved = target.copy(), False
    if not clear(want):
        lo, hi = 0.0, 1.0
        for _ in range(bisections):
            mid = 0.5 * (lo + hi)
            if clear(previous + mid * (want - previous)):
                lo = mid
            else:
                hi = mid
        want, moved = previous + lo * (want - previous), True

    traj = OnlineTrajectory(1 / 240, *limits, compiled=True)
    traj.reset(start, v)
    planner, state, plans = traj.scratch_plans()
    got = target.copy()
    was_moved, kept = pull_back(
        planner, state, plans, got, previous, step, stride, bisections, clearance.path_args(lowest)
    )
    assert (was_moved, got.tolist()) == (moved, want.tolist())
    if kept >= 0:  # the kept plan, the plan to the final target, becomes the online plan
        traj.keep_scratch(kept, got)
        traj.set_target(got)
        ref.set_target(want)
        samples = traj.samples(60)
        assert samples is not None and samples.tolist() == ref.samples(60).tolist()
