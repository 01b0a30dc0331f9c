"""The guard: watchdog, stale feedback, e-stop, ramp-in, refused input, raw mode."""

from __future__ import annotations

import numpy as np
import pytest

from anthro_stack.command import stream_limits
from anthro_stack.config import GuardConfig, load_controller_config
from anthro_stack.safety.guard import SafetyGuard
from anthro_stack.sim import Scene
from anthro_stack.targets.base import TargetError
from anthro_stack.targets.kinematic import KinematicTarget
from anthro_stack.targets.pybullet import PyBulletTarget
from anthro_stack.types import Status
from tests.robots import HOME_ARM, JOINTS
from tests.safety.test_limits import check_stream

DT = 1.0 / 240.0
CFG = load_controller_config()
LIM = stream_limits(CFG)
Q0 = np.array([*HOME_ARM, 0.04])


def make(config: GuardConfig = CFG.guard, q0: np.ndarray = Q0):
    target = KinematicTarget(q0, DT)
    guard = SafetyGuard(target, LIM, config, names=JOINTS)
    guard.start()
    return target, guard


def written(target: KinematicTarget) -> np.ndarray:
    return np.array([c.position for c in target.commands])


def moving_guard():
    """A guard whose stream moves at speed on the shoulder joint."""
    target, guard = make()
    wish = Q0.copy()
    for _ in range(60):
        guard.feed()
        wish[0] += 0.008
        guard.tick(wish)
    assert abs(guard.v[0]) > 1.0
    return target, guard


def test_first_command_equals_measured_state():
    q0 = Q0 + np.r_[0.3, -0.2, 0.1, 0.2, -0.4, 0.1, 0.1, 0.01]
    target, guard = make(q0=q0)
    guard.feed()
    guard.tick(q0 + 0.5)  # a far wish: the guard ramps in, no jump
    first = target.commands[0]
    step = np.abs(first.position - q0)
    assert np.all(step <= LIM.max_jerk * DT**3 * (1 + 1e-6) + 1e-12)


def test_watchdog_trips_within_one_tick_and_stops_within_limits():
    target, guard = moving_guard()
    t_feed = guard.last_feed
    statuses = []
    for _ in range(400):
        statuses.append((target.now(), guard.tick(None).status))
    first_hold = next(t for t, s in statuses if s is Status.HOLD_STALE_COMMAND)
    assert first_hold - t_feed <= CFG.guard.command_timeout + DT + 1e-9
    assert guard.at_rest or np.abs(guard.v).max() < 1e-3
    Q = written(target)
    assert np.all(Q >= LIM.lower) and np.all(Q <= LIM.upper)
    # and it keeps writing (a hold is a command stream)
    assert len(target.commands) == 60 + 400


def test_stale_feedback_faults_and_stops_until_reset():
    target, guard = moving_guard()
    target.freeze_feedback()
    statuses = [guard.tick(guard.q).status for _ in range(300)]
    n_ok = next(i for i, s in enumerate(statuses) if s is Status.FAULT_FEEDBACK)
    assert n_ok <= int(np.ceil(CFG.guard.feedback_timeout / DT)) + 1
    assert all(s is Status.FAULT_FEEDBACK for s in statuses[n_ok:])
    assert np.abs(guard.v).max() < 1e-3
    assert guard.reset() is False  # feedback still stale
    target.feedback_frozen_at = None
    assert guard.reset() is True
    guard.feed()
    assert guard.tick(guard.q).status is Status.OK


def test_estop_latches_until_reset_then_motion_resumes_cleanly():
    target, guard = moving_guard()
    guard.estop()
    for _ in range(200):
        guard.feed()  # even with fresh commands
        assert guard.tick(guard.q + 0.3).status is Status.ESTOP
    assert np.abs(guard.v).max() < 1e-3
    assert guard.reset()
    wish = guard.q.copy()
    for _ in range(100):
        guard.feed()
        wish[0] -= 0.004
        guard.tick(wish)
    Q = written(target)
    V = np.diff(Q, axis=0) / DT
    A = np.diff(V, axis=0) / DT
    Jk = np.diff(A, axis=0) / DT
    assert np.all(np.abs(V) <= LIM.max_velocity * (1 + 1e-5))
    assert np.all(np.abs(A) <= LIM.max_acceleration * (1 + 1e-5))
    assert np.all(np.abs(Jk) <= LIM.max_jerk * (1 + 1e-5))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_wish_is_refused_and_counted(bad):
    target, guard = make()
    wish = Q0.copy()
    wish[3] = bad
    guard.feed()
    assert guard.tick(wish).status is Status.HOLD_STALE_COMMAND
    assert guard.counters.refused_inputs == 1
    assert np.all(np.isfinite(target.commands[-1].position))


def test_faulty_target_faults_the_guard():
    target, guard = make()

    def faults():
        return ("motor 3 over temperature",)

    target.faults = faults  # type: ignore[method-assign]
    guard.feed()
    assert guard.tick(Q0).status is Status.FAULT_FEEDBACK
    assert "over temperature" in guard.fault


def test_start_refuses_a_non_finite_measured_state():
    target = KinematicTarget(np.r_[Q0[:7], np.nan], DT)
    with pytest.raises(TargetError, match="not finite"):
        SafetyGuard(target, LIM, CFG.guard, names=JOINTS).start()
    assert not target.enabled


def test_raw_mode_passes_jumps_but_keeps_position_bounds():
    target = KinematicTarget(Q0, DT)
    guard = SafetyGuard(target, LIM, CFG.guard, rate_limit=False, names=JOINTS)
    guard.start()
    guard.feed()
    far = Q0 + 0.5
    far[7] = 1.0
    guard.tick(far)
    q = target.commands[-1].position
    assert np.all(q <= LIM.upper) and q[0] == far[0]


def test_raw_mode_has_no_tracking_reflex_a_lagging_arm_is_what_it_streams():
    """The raw path streams each IK solution as one jump, so the measured state lags the
    command by a whole step: that must not fault (a reflex would freeze the arm on its first
    action). Feedback outside the plausible bounds still faults."""
    target = KinematicTarget(Q0, DT)
    guard = SafetyGuard(target, LIM, CFG.guard, rate_limit=False, names=JOINTS)
    guard.start()
    jump = Q0.copy()
    jump[1] += 2.0 * CFG.guard.max_tracking_error[0]
    for _ in range(3):
        guard.feed()
        assert guard.tick(jump).status is not Status.FAULT_FEEDBACK
        target.q = Q0.copy()  # the motors have not caught up
    assert guard.fault is None and target.commands[-1].position[1] == jump[1]
    target.q = Q0.copy()
    target.q[5] = LIM.upper[5] + 0.5
    guard.feed()
    assert guard.tick(jump).status is Status.FAULT_FEEDBACK and "implausible" in guard.fault


def test_feedback_outside_the_limits_faults_naming_the_joint():
    """A well-formed state far outside a joint's limits cannot be true: fault at once, and the
    stream is not moved towards it."""
    target, guard = make()
    guard.feed()
    guard.tick(Q0)
    target.q = target.q.copy()
    target.q[5] = LIM.upper[5] + 0.5  # wrist_flexion, 0.5 rad past its bound
    assert guard.tick(Q0).status is Status.FAULT_FEEDBACK
    assert "wrist_flexion" in guard.fault and "implausible" in guard.fault
    written = target.commands[-1].position
    assert written[5] <= LIM.upper[5]
    target.q[5] = LIM.upper[5] + 0.5  # (the kinematic target follows the written stream)
    assert not guard.reset()  # refused while the feedback is still implausible
    target.q[5] = LIM.upper[5]
    assert guard.reset() and guard.tick(Q0).status is not Status.FAULT_FEEDBACK


def test_feedback_just_past_the_bounds_is_plausible():
    """Contact can push a joint slightly past the stream's bounds (measured <= 0.02 rad)."""
    q0 = Q0.copy()
    q0[0] = LIM.upper[0]  # the stream at the bound, so the tracking reflex stays quiet
    target, guard = make(q0=q0)
    guard.feed()
    target.q = target.q.copy()
    target.q[0] = LIM.upper[0] + 0.03
    assert guard.tick(q0).status is not Status.FAULT_FEEDBACK


def test_tracking_error_beyond_the_threshold_faults_and_stops():
    """The collision reflex: a joint held back (blocked, in a collision) while its command
    moves on faults once |command - measured| passes guard.max_tracking_error; the stream
    then stops within the limits, and a reset restarts it where the arm is."""
    target, guard = make()
    limit = CFG.guard.max_tracking_error[0]
    blocked = Q0[1]
    wish = Q0.copy()
    status = Status.OK
    ticks = 0
    while ticks < 2000:
        ticks += 1
        guard.feed()
        wish[1] = min(wish[1] + 0.01, LIM.upper[1])
        status = guard.tick(wish).status
        target.q = target.q.copy()
        target.q[1] = blocked  # the joint does not follow
        if status is Status.FAULT_FEEDBACK:
            break
    assert status is Status.FAULT_FEEDBACK
    assert "tracking error: shoulder_abduction" in guard.fault
    # it faulted on the first tick whose check saw the error past the threshold
    assert ticks > 1
    assert abs(target.commands[-3].position[1] - blocked) <= limit
    assert abs(target.commands[-2].position[1] - blocked) > limit
    # the stop stays inside the rate limits and brings the stream to rest
    for _ in range(400):
        guard.feed()
        guard.tick(wish)
        target.q = target.q.copy()
        target.q[1] = blocked
    Q = written(target)
    V = np.diff(Q, axis=0) / DT
    assert np.all(np.abs(V) <= LIM.max_velocity * (1 + 1e-5))
    assert guard.at_rest
    assert guard.reset()
    assert guard.q[1] == pytest.approx(blocked)  # restarted where the arm is
    assert guard.tick(guard.q).status is not Status.FAULT_FEEDBACK


def test_tracking_within_the_threshold_is_quiet():
    target, guard = make()
    target.q = target.q.copy()
    target.q[:7] += 0.9 * CFG.guard.max_tracking_error[0]
    target.q[7] += 0.9 * CFG.guard.max_tracking_error[1]
    guard.feed()
    # (the kinematic target then follows the stream: the offset only lasts one tick)
    assert guard.tick(Q0).status is not Status.FAULT_FEEDBACK


def test_tick_returns_the_command_it_wrote():
    target = KinematicTarget(Q0, DT)
    guard = SafetyGuard(target, LIM, CFG.guard, names=JOINTS)
    start = guard.start()
    assert np.array_equal(start.position, Q0) and not start.velocity.any()
    guard.feed()
    far = guard.tick(Q0 + 0.2)  # too far for one tick: the guard limits the step
    assert far.command is target.commands[-1]
    assert far.modified and far.status is Status.CLAMPED
    guard.feed()
    held = guard.tick(None)  # no wish: the guard holds (a stop), which is a modification
    assert held.command is target.commands[-1] and held.modified


@pytest.mark.parametrize("field", ["position", "velocity"])
def test_non_finite_feedback_faults_and_stops(field):
    """A NaN anywhere in the measured state (a position or a velocity) faults at once; the
    stream stops from where it was instead of following the broken reading."""
    target, guard = moving_guard()
    if field == "position":
        target.q = target.q.copy()
        target.q[2] = np.nan
    else:
        target.v = np.full(len(Q0), np.nan)
    tick = guard.tick(Q0 + 0.5)
    assert tick.status is Status.FAULT_FEEDBACK and guard.fault == "feedback not finite"
    assert np.isfinite(tick.command.position).all() and tick.modified


def test_feedback_of_the_wrong_shape_faults_naming_the_shape():
    """A target that reports 7 joints instead of 8 faults (its readings cannot be checked)."""
    target, guard = make()
    guard.feed()
    target.q = Q0[:7].copy()
    assert guard.tick(Q0).status is Status.FAULT_FEEDBACK
    assert guard.fault == "feedback has shape (7,), expected (8,)"


def test_a_tick_whose_feedback_faults_counts_nothing_else():
    """The fault outranks the watchdog and a refused wish on the same tick: status
    FAULT_FEEDBACK, and neither counter moves."""
    target, guard = make()
    guard.feed()
    guard.tick(Q0)
    target.q = target.q.copy()
    target.q[5] = LIM.upper[5] + 0.5  # implausible
    tick = guard.tick(Q0[:7])  # and a wish of the wrong shape
    assert tick.status is Status.FAULT_FEEDBACK
    assert guard.counters.refused_inputs == 0 and guard.counters.stale_command_ticks == 0


@pytest.mark.parametrize(
    ("bad", "status"),
    [("jump", Status.CLAMPED), ("nan", Status.HOLD_STALE_COMMAND),
     ("watchdog", Status.HOLD_STALE_COMMAND), ("bound", Status.CLAMPED)],
)  # fmt: skip
def test_an_unplain_tick_in_a_plan_is_the_guards_to_shape(bad, status, kin):
    """Twelve ticks of a Ruckig plan, the eighth made unplain (a jump the rate limiter must
    shape, a non-finite wish, the watchdog running out, a wish past the position bound): the
    seven before it are written as planned, the eighth gets the guard's status, and the
    written stream stays inside every bound."""
    from anthro_stack.command import CommandLayer

    with Scene() as scene:
        scene.reset_joints(Q0)
        target = PyBulletTarget(scene)
        layer = CommandLayer(target, CFG, kin=kin, clip_limit=0.05, action_mode="scale")
        layer.start()
        layer.act(np.array([1.0, -0.5, 0.3, 0.0]))
        layer.tick()
        guard = layer.guard
        wishes = np.array([layer.trajectory.step_position() for _ in range(12)])
        if bad == "jump":
            wishes[7:, 0] += 0.3
        elif bad == "nan":
            wishes[7, 3] = np.nan
        elif bad == "bound":
            wishes[7:, 1] = LIM.upper[1] + 0.1
        elif bad == "watchdog":  # the last feed as long ago as the timeout allows at tick 8
            guard.last_feed = target.now() + 7 * DT - CFG.guard.command_timeout - 1e-9
        ticks = [guard.tick(w) for w in wishes]
        assert [t.status for t in ticks[:7]] == [Status.OK] * 7
        written = [t.command.position.tolist() for t in ticks[:7]]
        assert written == wishes[:7].tolist()
        assert ticks[7].status is status and ticks[7].modified
        check_stream(np.array([t.command.position for t in ticks]), guard.limits, DT)


class _FrameHook:
    """A TickHook that acts once, at the first tick ending at ``due`` or later."""

    def __init__(self, due: float) -> None:
        self.due, self.calls = due, []

    def __call__(self, t: float) -> None:
        if t + 1e-9 >= self.due and not self.calls:
            self.calls.append(t)

    def next_due(self) -> float:
        return np.inf if self.calls else self.due


def test_a_targets_work_between_ticks_runs_when_it_is_due():
    """A perturbed episode with a hook due at its 3rd tick: over 7 ticks the hook is called
    once, at the 3rd tick's end."""
    from anthro_stack.targets.pybullet import Actuation

    with Scene() as scene:
        target = PyBulletTarget(scene)
        target.configure(Actuation(latency_ticks=1), np.random.default_rng(0))
        hook = _FrameHook(3 * target.dt)
        target.after_tick.append(hook)
        guard = SafetyGuard(target, LIM, CFG.guard, names=JOINTS)
        guard.start()
        guard.feed()
        assert all(guard.tick(guard.q).status is Status.OK for _ in range(7))
        assert len(hook.calls) == 1 and hook.calls[0] == pytest.approx(3 * target.dt)
