"""The whole command layer: any action sequence yields a stream within every bound."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from anthro_stack.command import CommandLayer
from anthro_stack.config import load_controller_config
from anthro_stack.targets.kinematic import KinematicTarget
from anthro_stack.types import Status
from tests.robots import HOME_ARM, ROBOT

CFG = load_controller_config()
DT = 1.0 / CFG.rates.control
Q0 = np.array([*HOME_ARM, 0.04])

action_values = st.one_of(
    st.floats(-1.0, 1.0),
    st.sampled_from([np.nan, np.inf, -np.inf, 1e9, -1e9, 0.5, -0.5]),
)
actions = st.lists(st.lists(action_values, min_size=4, max_size=4), min_size=1, max_size=6)


@pytest.fixture(scope="module")
def shared_kin():
    from anthro_stack.control.ik import ArmKinematics

    return ArmKinematics(robot=ROBOT)


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(seq=actions, start=st.lists(st.floats(-0.3, 0.3), min_size=8, max_size=8))
def test_any_action_sequence_stays_within_limits_and_workspace(shared_kin, seq, start):
    layer_probe = CommandLayer(KinematicTarget(Q0, DT), CFG, kin=shared_kin, action_mode="clip")
    lo, hi = layer_probe.joint_lower, layer_probe.joint_upper
    q0 = np.clip(Q0 + np.array(start) * np.r_[np.ones(7), 0.1], lo, hi)
    target = KinematicTarget(q0, DT)
    layer = CommandLayer(target, CFG, kin=shared_kin, action_mode="clip")
    layer.start()
    for a in seq:
        report = layer.step(np.array(a))
        if report.refused:
            assert report.status is Status.HOLD_STALE_COMMAND
        else:
            assert np.all(report.hand_target >= layer.ws_lower)
            assert np.all(report.hand_target <= layer.ws_upper)
    Q = np.array([q0, q0, q0] + [c.position for c in target.commands])
    lim = layer.limits
    slack = 1 + 1e-5
    assert np.all(Q >= lim.lower - 1e-12) and np.all(Q <= lim.upper + 1e-12)
    V = np.diff(Q, axis=0) / DT
    A = np.diff(V, axis=0) / DT
    Jk = np.diff(A, axis=0) / DT
    assert np.all(np.abs(V) <= lim.max_velocity * slack)
    assert np.all(np.abs(A) <= lim.max_acceleration * slack)
    assert np.all(np.abs(Jk) <= lim.max_jerk * slack)


def test_refused_action_is_counted_and_holds(shared_kin):
    target = KinematicTarget(Q0, DT)
    layer = CommandLayer(target, CFG, kin=shared_kin, action_mode="clip")
    layer.start()
    layer.step(np.array([0.05, 0.0, 0.0, 0.0]))
    report = layer.step(np.array([np.nan, 0.0, 0.0, 0.0]))
    assert report.refused and layer.refused_actions == 1
    for _ in range(10):
        layer.step(np.array([np.inf, 0, 0, 0]))
    assert np.abs(layer.guard.v).max() < 1e-3  # stopped and holding


def test_a_non_finite_measured_state_raises_the_iks_error(shared_kin):
    """Joint feedback that is not finite makes a hand target that is not: the layer raises
    what the IK raises, before anything reaches the trajectory."""
    target = KinematicTarget(Q0, DT)
    layer = CommandLayer(target, CFG, kin=shared_kin, action_mode="clip")
    layer.start()
    before = layer.joint_target.copy()
    target.q[2] = np.nan
    with pytest.raises(ValueError, match="target_position must be finite"):
        layer.act(np.array([0.01, 0.0, 0.0, 0.0]))
    assert np.array_equal(layer.joint_target, before)


def test_actions_move_the_hand_by_the_clipped_delta(shared_kin):
    target = KinematicTarget(Q0, DT)
    layer = CommandLayer(target, CFG, kin=shared_kin, clip_limit=0.02, action_mode="clip")
    layer.start()
    p0 = layer.hand_position(target.read_state().position)
    for _ in range(8):
        report = layer.step(np.array([0.5, 0.0, 0.0, 0.0]))  # clipped to 0.02 m per step
        assert report.action_clipped and report.status >= Status.CLAMPED
    p1 = layer.hand_position(target.read_state().position)
    # Targets are relative to the *measured* hand (paper eq. 9), so the hand trails the
    # commanded 8 x 2 cm while it accelerates, but it never overshoots and moves along x.
    d = p1 - p0
    assert 0.05 < d[0] <= 0.16 + 1e-3
    assert np.abs(d[1:]).max() < 0.01


def test_clip_limit_is_validated(shared_kin):
    layer = CommandLayer(KinematicTarget(Q0, DT), CFG, kin=shared_kin, action_mode="clip")
    for bad in (0.0, -0.1, 2.0, np.nan):
        with pytest.raises(ValueError, match="clip limit"):
            layer.set_clip_limit(bad)


# Two states inside every limit on which Ruckig 0.19.4 raised and killed training runs
# (issue 12; dt 1/240 s, the layer's planning limits). Position, velocity, acceleration, target.
RUCKIG_FAILURES = [
    (
        [
            -0.3406573934314888,
            -0.009041724503235156,
            0.6008534496602647,
            1.835062589554362,
            1.511261700876309,
            0.3034518513127934,
            -0.5740566639249375,
            0.005,
        ],
        [
            -0.7100593417755297,
            0.1436552446735665,
            0.2454574759567437,
            0.7608554431781027,
            0.2784412173968637,
            -0.2165991485128438,
            -0.0437949591822813,
            0.0,
        ],
        [9.0442700647306, 0, 0, -6.290585414331062, 0, 0, 0, 0],
        [
            -0.3778215764905311,
            0.006347615408176768,
            0.6233833758332812,
            1.877706942739334,
            1.54,
            0.2797197115306403,
            -0.58,
            0.005,
        ],
    ),
    (
        [
            0.5207477939232125,
            1.458057823928906,
            0.5444661956048902,
            1.198093138279576,
            0.254262397979928,
            0.1924056120292085,
            0.1086666456336051,
            0.005,
        ],
        [
            -1.636285067364635,
            -0.4657380316821219,
            -2.272140203513562,
            0.7285727897778126,
            0.1609741344860913,
            0.5708789074532593,
            0.2217679665383721,
            0.0,
        ],
        [0.3666761912271314, -2.353684052860897, -0.9515506057155507, 0, 0, 0, 0, 0],
        [
            -0.84,
            0.992896744547789,
            -1.27229648471919,
            1.851540710099593,
            0.4088076228913657,
            0.7198388233099671,
            0.32,
            0.005,
        ],
    ),
]


@pytest.mark.parametrize("case", range(len(RUCKIG_FAILURES)))
def test_planner_failure_becomes_a_guard_stop_not_an_exception(shared_kin, case):
    q, v, a, goal = (np.array(x, dtype=float) for x in RUCKIG_FAILURES[case])
    # Ruckig alone still refuses this state (if a newer Ruckig accepts it, the layer's path
    # below is no longer exercised by this case and the regression needs a new state).
    from anthro_stack.control.trajectory import TrajectoryError

    probe = CommandLayer(KinematicTarget(q, DT), CFG, kin=shared_kin, action_mode="clip").trajectory
    probe.reset(q, v, a)
    probe.set_target(goal)
    with pytest.raises(TrajectoryError):
        probe.step_position()

    from tests.golden.scenarios import in_planner_failure

    target, layer = in_planner_failure(RUCKIG_FAILURES[case], CFG, shared_kin)
    statuses = [layer.tick() for _ in range(20)]
    assert statuses[0] is Status.PLANNER_STOP
    assert layer.planner_failures >= 1 and "ruckig" in layer.last_planner_error.lower()
    # The next action plans again from what the guard wrote, and the arm moves on.
    for _ in range(5):
        report = layer.step(np.array([0.0, 0.0, 0.01, 0.0]))
    assert report.status < Status.PLANNER_STOP
    Q = np.array([q - v * DT, q] + [c.position for c in target.commands])
    lim = layer.limits
    V = np.diff(Q, axis=0) / DT
    assert np.all(np.abs(V) <= lim.max_velocity * (1 + 1e-5))
    A = np.diff(V, axis=0)[1:] / DT
    assert np.all(np.abs(A) <= lim.max_acceleration * (1 + 1e-5))


def _plan_check_trace(kin, seq, clip, gripper_blocked):  # type: ignore[no-untyped-def]
    """Actions with a cube right under the hand: per step (status, clearance_clamped, joint
    target), and the written stream."""
    from anthro_stack.control.clearance import ObjectBox

    start = np.array([*HOME_ARM, 0.005])
    target = KinematicTarget(start, DT)
    layer = CommandLayer(
        target, CFG, kin=kin, clip_limit=clip, action_mode="scale",
        gripper_blocked=gripper_blocked,
    )  # fmt: skip
    x, y, _ = layer.hand_position(start)
    cube = ObjectBox(np.array([x, y, 0.025]), 0.3, (0.025,) * 3)
    layer.start()
    trace = []
    for a in seq:
        r = layer.step(np.array(a), cube)
        trace.append((r.status, r.clearance_clamped, layer.joint_target.copy()))
    return trace, np.array([c.position for c in target.commands]), layer


def test_the_plan_check_pulls_targets_back_and_the_stream_stays_clear(shared_kin):
    """Full-speed actions down onto the cube and into the table: the plan check pulls targets
    back (a check that always passed would fail this), and no written command puts a point of
    the arm below the table's floor."""
    down = [(0.0, 0.0, -1.0, 0.0), (1.0, -1.0, -1.0, 0.0), (-1.0, 1.0, -1.0, -1.0)] * 3
    trace, stream, layer = _plan_check_trace(shared_kin, down, 0.15, True)
    assert sum(clamped for _, clamped, _ in trace) >= 3
    clearance = layer.clearance
    lowest = min(clearance.min_height(q[:7], q[7]) for q in stream[::5])
    assert lowest >= clearance.floor - CFG.clearance.tolerance - 1e-6, lowest
