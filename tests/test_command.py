"""The whole command layer: any action sequence yields a stream within every bound."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from anthro_stack.command import CommandLayer
from anthro_stack.config import load_controller_config
from anthro_stack.robot import HOME_ARM
from anthro_stack.targets.kinematic import KinematicTarget
from anthro_stack.targets.pybullet import PyBulletTarget
from anthro_stack.types import Status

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

    return ArmKinematics()


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(seq=actions, start=st.lists(st.floats(-0.3, 0.3), min_size=8, max_size=8))
def test_any_action_sequence_stays_within_limits_and_workspace(shared_kin, seq, start):
    layer_probe = CommandLayer(KinematicTarget(Q0, DT), CFG, kin=shared_kin)
    lo, hi = layer_probe.joint_lower, layer_probe.joint_upper
    q0 = np.clip(Q0 + np.array(start) * np.r_[np.ones(7), 0.1], lo, hi)
    target = KinematicTarget(q0, DT)
    layer = CommandLayer(target, CFG, kin=shared_kin)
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
    layer = CommandLayer(target, CFG, kin=shared_kin)
    layer.start()
    layer.step(np.array([0.05, 0.0, 0.0, 0.0]))
    report = layer.step(np.array([np.nan, 0.0, 0.0, 0.0]))
    assert report.refused and layer.refused_actions == 1
    for _ in range(10):
        layer.step(np.array([np.inf, 0, 0, 0]))
    assert np.abs(layer.guard.v).max() < 1e-3  # stopped and holding


@pytest.mark.parametrize("one_call", [True, False])
def test_a_non_finite_measured_state_raises_the_iks_error_on_either_path(shared_kin, one_call):
    """Joint feedback that is not finite makes a hand target that is not: the one compiled
    call makes no target of it and the layer raises what the IK raises, as one call at a time
    does, before anything reaches the trajectory."""
    target = KinematicTarget(Q0, DT)
    layer = CommandLayer(target, CFG, kin=shared_kin, compiled_act=one_call)
    assert (layer._action_model is not None) is one_call
    layer.start()
    before = layer.joint_target.copy()
    target.q[2] = np.nan
    with pytest.raises(ValueError, match="target_position must be finite"):
        layer.act(np.array([0.01, 0.0, 0.0, 0.0]))
    assert np.array_equal(layer.joint_target, before)


class _ReadOnlyStateTarget(KinematicTarget):
    """A target whose joint readings are read-only arrays (as a frozen buffer's would be)."""

    def read_state(self):
        state = super().read_state()
        for array in (state.position, state.velocity):
            array.setflags(write=False)
        return state


def test_read_only_inputs_compile_nothing_in_the_loop(shared_kin, compiled_specializations):
    """The compiled call is loaded when the layer is built, for the types the loop passes:
    read-only actions, joint readings and object centres are copied to them, not compiled for
    on the first action."""
    from anthro_stack.control.clearance import ObjectBox

    layer = CommandLayer(_ReadOnlyStateTarget(Q0, DT), CFG, kin=shared_kin, action_mode="scale")
    layer.start()
    before = compiled_specializations()
    action = np.array([0.3, -0.2, -0.5, 0.4])
    action.setflags(write=False)
    center = np.array([0.35, 0.0, 0.025])
    center.setflags(write=False)
    for obj in (None, ObjectBox(center, 0.2, (0.025,) * 3)):
        layer.step(action, obj)
    assert compiled_specializations() == before


def test_actions_move_the_hand_by_the_clipped_delta(shared_kin):
    target = KinematicTarget(Q0, DT)
    layer = CommandLayer(target, CFG, kin=shared_kin, clip_limit=0.02)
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
    layer = CommandLayer(KinematicTarget(Q0, DT), CFG, kin=shared_kin)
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

    probe = CommandLayer(KinematicTarget(q, DT), CFG, kin=shared_kin).trajectory
    probe.reset(q, v, a)
    probe.set_target(goal)
    with pytest.raises(TrajectoryError):
        probe.step_position()

    target = KinematicTarget(q, DT)
    layer = CommandLayer(target, CFG, kin=shared_kin)
    layer.start()
    # Put the layer in the failing state: the guard's stream and the planner at (q, v, a).
    layer.guard.q, layer.guard.v, layer.guard.a = q.copy(), v.copy(), a.copy()
    target.v = v.copy()
    layer.trajectory.reset(q, v, a)
    layer.trajectory.set_target(goal)
    layer.guard.feed()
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


class _PythonTicksTarget(PyBulletTarget):
    """The PyBullet target without its compiled stream: every tick through the guard's tick."""

    def stream(self):
        return None


@settings(
    max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    seq=st.lists(
        st.one_of(
            st.lists(action_values, min_size=4, max_size=4),
            st.sampled_from(["estop", "reset", "stall"]),
        ),
        min_size=1,
        max_size=8,
    ),
    clip=st.sampled_from([0.05, 0.5]),
)
def test_the_compiled_stream_writes_what_the_python_ticks_write(shared_kin, seq, clip):
    """The same actions, e-stops, resets and watchdog stalls on two PyBullet arms: one with
    the guard's compiled stream, one with every tick in Python. Bit for bit the same stream,
    reports, counters and measured states after every step."""
    from anthro_stack.sim import Scene

    runs = []
    with Scene(with_cube=True) as s1, Scene(with_cube=True) as s2:
        for scene, cls in ((s1, PyBulletTarget), (s2, _PythonTicksTarget)):
            scene.reset_joints(Q0)
            target = cls(scene)
            layer = CommandLayer(target, CFG, kin=shared_kin, clip_limit=clip, action_mode="scale")
            layer.start()
            trace = []
            for item in seq:
                if item == "estop":
                    layer.estop()
                    report = layer.step(np.zeros(4))
                elif item == "reset":
                    layer.reset_estop()
                    report = layer.step(np.zeros(4))
                elif item == "stall":  # no action for longer than the watchdog's timeout
                    for _ in range(int(CFG.guard.command_timeout / DT) + 3):
                        layer.tick()
                    report = None
                else:
                    report = layer.step(np.array(item))
                state = target.read_state()
                trace.append((
                    None if report is None else (report.status, report.refused,
                                                 report.action_clipped, report.clearance_clamped),
                    layer.guard.q.tolist(), layer.guard.v.tolist(), layer.guard.a.tolist(),
                    layer.written.position.tolist(), layer.written.timestamp,
                    state.position.tolist(), state.velocity.tolist(), target.now(),
                    layer.guard.fault, layer.guard.estopped,
                ))  # fmt: skip
            c = layer.guard.counters
            runs.append((trace, c.ticks, c.modified_ticks, c.refused_inputs,
                         c.stale_command_ticks, c.streamed_ticks))  # fmt: skip
    streamed, python = runs
    assert streamed[:-1] == python[:-1]
    assert python[-1] == 0
    # (that the stream runs at all is asserted where it must: tests/envs/test_envs.py and the
    # hand-over test in tests/safety/test_guard.py; here an e-stop first may leave it unused)


@settings(
    max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    seq=st.lists(
        st.tuples(
            st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 0.3), st.floats(-1.0, 1.0)
        ),
        min_size=1,
        max_size=10,
    ),
    clip=st.sampled_from([0.05, 0.15]),
    cube_offset=st.tuples(st.floats(-0.04, 0.04), st.floats(-0.04, 0.04)),
    gripper_blocked=st.booleans(),
)
def test_the_compiled_plan_check_keeps_what_the_python_check_keeps(
    shared_kin, seq, clip, cube_offset, gripper_blocked
):
    """Actions into the table and onto a cube under the hand, on three layers: one makes each
    action's target in one compiled call (the default), one calls the IK, the clearance step
    and the compiled plan check one by one, the third plans with Ruckig's binding and checks
    in Python. Bit for bit the same targets, reports and streams."""
    _compare_plan_checks(shared_kin, seq, clip, cube_offset, gripper_blocked)


def _compare_plan_checks(kin, seq, clip, cube_offset, gripper_blocked):
    from anthro_stack.control import ruckig_c
    from anthro_stack.control.clearance import ObjectBox

    if ruckig_c.load() is None:
        pytest.skip(f"no compiled Ruckig: {ruckig_c.unavailable()}")
    start = np.array([*HOME_ARM, 0.005])
    runs = []
    for compiled, one_call in ((True, True), (True, False), (False, False)):
        target = KinematicTarget(start, DT)
        layer = CommandLayer(
            target, CFG, kin=kin, clip_limit=clip, action_mode="scale",
            gripper_blocked=gripper_blocked, compiled_plans=compiled, compiled_act=one_call,
        )  # fmt: skip
        assert layer.trajectory.compiled is compiled
        assert (layer._action_model is not None) is one_call
        x, y, _ = layer.hand_position(start)
        cube = ObjectBox(
            np.array([x + cube_offset[0], y + cube_offset[1], 0.025]), 0.3, (0.025,) * 3
        )
        layer.start()
        trace = []
        for a in seq:
            r = layer.step(np.array(a), cube)
            trace.append((
                r.status, r.clearance_clamped, layer.joint_target.tolist(), r.action_clipped,
                r.envelope_clamped, r.hand_target.tolist(), r.grip_target, r.ik_position_error,
                None if layer._keepout is None else [k.tolist() for k in layer._keepout],
            ))  # fmt: skip
        runs.append((trace, [c.position.tolist() for c in target.commands]))
    assert runs[0] == runs[1] == runs[2]
    return [(status, clamped, q) for status, clamped, q, *_ in runs[0][0]]


def test_the_plan_check_comparison_pulls_targets_back(shared_kin):
    """The comparison above on full-speed actions down onto the cube and into the table: the
    checks pull targets back there (a check that always passed would fail this)."""
    down = [(0.0, 0.0, -1.0, 0.0), (1.0, -1.0, -1.0, 0.0), (-1.0, 1.0, -1.0, -1.0)] * 3
    trace = _compare_plan_checks(shared_kin, down, 0.15, (0.0, 0.0), True)
    assert sum(clamped for _, clamped, _ in trace) >= 3
