"""The motor-safe command layer: policy action -> joint commands on a Target.

Per policy step (:meth:`CommandLayer.act`):

1. **Action clip scaling** - the policy's ``[dx, dy, dz, dgrip]`` becomes metres per step,
   the one place this happens: in ``"scale"`` mode the action in [-1, 1] (clipped there) times
   the current limit, in ``"clip"`` mode (paper eq. 8) the action is metres, clipped to the
   limit. With the gripper blocked (Push) the pads are commanded closed. Saturation is
   reported (``StepReport.action_clipped``); a non-finite action is refused: the arm stops and
   holds.
2. **Cartesian envelope** - hand target = *measured* hand position + delta (paper eq. 9),
   clamped to the workspace box; grip target = measured opening + dgrip, clamped to the hand's
   range.
3. **Whole-arm IK** (hand down) -> joint targets, kept inside the joint limits minus a margin,
   then **whole-arm clearance** (:mod:`anthro_stack.control.clearance`): the target is moved
   so that no point of the arm's collision shapes is below the table (and, with
   ``[clearance] object_links``, the hand does not land on the task's object where the robot
   perceives it), and shortened where the path to it would cross
   (:mod:`anthro_stack.control.path_check`; reported as ``StepReport.clearance_clamped``).
Steps 1-3 run in one compiled call where the setting allows (the pinocchio IK, the clearance
step, the compiled Ruckig: the default; :mod:`anthro_stack.control.action_target`), otherwise
one call at a time; the two make the same targets bit for bit.

4. Per control tick (:meth:`CommandLayer.tick`): **Ruckig** samples a jerk-limited trajectory
   to those targets and the **safety guard** writes it to the target.

``raw=True`` is the paper's path, for comparison only: the IK solution goes straight to the
target as the position command of every tick (no Ruckig; the guard checks only finiteness and
position bounds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit, typeof

from anthro_stack.bundle import Bundle
from anthro_stack.config import ACTION_MODES, DEFAULT_CLIP_LIMIT, ControllerConfig, check_clip_limit
from anthro_stack.control.action_target import MADE, action_target, bound_action, not_made
from anthro_stack.control.clearance import Clearance, Keepout, ObjectBox
from anthro_stack.control.ik import ArmKinematics, IKOptions, seeded_args, solve_ik
from anthro_stack.control.path_check import pull_back
from anthro_stack.control.trajectory import OnlineTrajectory, TrajectoryError
from anthro_stack.robot import ARM_JOINTS, HOME_ARM, JOINTS, hand_down_rotation, load_arm_model
from anthro_stack.safety.guard import SafetyGuard
from anthro_stack.safety.limits import StreamLimits
from anthro_stack.targets.base import Target, stream_read
from anthro_stack.types import JointCommand, Status

N_ARM = len(ARM_JOINTS)
#: Fractions of the configured velocity, acceleration and jerk limits that Ruckig plans with.
#: The guard enforces the full limits on what it writes; the headroom keeps it from stepping in
#: on a normal plan (its finite-difference state lags the plan slightly) and, for jerk, leaves
#: room for the motor's tracking: PyBullet's measured joint jerk runs up to ~1.3x the commanded.
PLANNING_FRACTION = np.array([0.95, 0.95, 0.6])
#: the plan check's first pass takes every 8th sample and the end: over 1000 random Push
#: actions 61 % of the checked plans cross a floor and 39 % of such a plan's samples are below
#: it; with this first pass a check samples 17.8 of a plan's 30.5 points on average
#: (docs/results/diagnostics/path_passes.py)
PATH_CHECK_STRIDE = 8
#: :func:`_read_action_target`'s first result where the target's compiled read did not answer
READ_FAILED = -1


@njit(cache=True)
def _read_action_target(  # pragma: no cover - compiled
    data: Any,
    action: np.ndarray,
    scale: bool,
    limit: float,
    gripper_blocked: bool,
    measured: np.ndarray,
    previous: np.ndarray,
    obj: tuple[Any, ...],
    known: bool,
    last: tuple[np.ndarray, np.ndarray, np.ndarray],
    planner: np.uint64,
    state: np.ndarray,
    plans: np.ndarray,
    model: Bundle,
    q_target: np.ndarray,
    hand_target: np.ndarray,
) -> tuple[
    int, bool, bool, bool, float, bool, int, bool, np.ndarray, np.ndarray, np.ndarray, float
]:
    """:func:`~anthro_stack.control.action_target.action_target` (its arguments after
    ``data``) on the joints read into ``measured`` by the target's compiled read (``data``:
    what :meth:`Target.stream` returns; the numbers :meth:`Target.read_state` gives there), in
    the same call; :data:`READ_FAILED` (nothing else done) where the read did not answer."""
    velocity = np.empty(measured.size)
    if not stream_read(data, measured, velocity):
        return not_made(READ_FAILED, model, False, False, 0.0)
    return action_target(
        action, scale, limit, gripper_blocked, measured, previous, obj, known, last, planner,
        state, plans, model, q_target, hand_target,
    )  # fmt: skip


def _margins(config: ControllerConfig) -> np.ndarray:
    arm, hand = config.limits.position_margin
    return np.array([arm] * N_ARM + [hand])


def joint_target_bounds(config: ControllerConfig) -> tuple[np.ndarray, np.ndarray]:
    """Where the layer keeps its joint targets: URDF limits minus the configured margin."""
    model = load_arm_model()
    m = _margins(config)
    return model.lower(JOINTS) + m, model.upper(JOINTS) - m


def start_pose(config: ControllerConfig, hand_closed: bool) -> np.ndarray:
    """The episode's start pose [rad, m]: the arm at ``HOME_ARM``, the hand at its target bound
    (closed for a task with the pads blocked, Push; open otherwise)."""
    lower, upper = joint_target_bounds(config)
    return np.array([*HOME_ARM, lower[N_ARM] if hand_closed else upper[N_ARM]])


def stream_limits(config: ControllerConfig, guard_margin: float = 0.5) -> StreamLimits:
    """The guard's bounds: URDF position limits minus ``guard_margin`` x the configured margin
    (the layer keeps its own joint targets a full margin inside), and the configured rates."""
    model = load_arm_model()
    m = guard_margin * _margins(config)
    return StreamLimits(
        lower=model.lower(JOINTS) + m,
        upper=model.upper(JOINTS) - m,
        max_velocity=np.array(config.limits.max_velocity),
        max_acceleration=np.array(config.limits.max_acceleration),
        max_jerk=np.array(config.limits.max_jerk),
    )


@dataclass
class StepReport:
    """What one policy step did (the worst status of its ticks and of the action)."""

    status: Status = Status.OK
    hand_target: np.ndarray = field(default_factory=lambda: np.zeros(3))
    grip_target: float = 0.0
    ik_position_error: float = 0.0
    action_clipped: bool = False
    envelope_clamped: bool = False
    #: the clearance step moved the IK's answer or shortened the path to it
    clearance_clamped: bool = False
    refused: bool = False


class CommandLayer:
    """Clip -> envelope -> IK -> Ruckig -> guard -> target. See the module docstring.

    Args:
        target: where commands go. config: controller configuration.
        kin: kinematic model (shared, read-only use). clip_limit: initial clip [m per step].
        raw: the paper's path (comparison only).
        action_mode: ``"clip"`` (the action is metres; the default, for callers that command
            the hand directly) or ``"scale"`` (module docstring, step 1).
        gripper_blocked: the hand stays closed whatever the action's ``dgrip`` (Push).
        compiled_ticks: let the guard stream plain ticks in one compiled call where the target
            offers it (:meth:`step`); False sends every tick through :meth:`tick` (the same
            stream, for comparisons).
        compiled_plans: plan with the compiled Ruckig and check the clearance step's plans
            in one compiled call (:mod:`anthro_stack.control.path_check`); None: where this
            machine builds it; False: Ruckig's binding and the check in Python (the same
            targets and stream, for comparisons).
        compiled_act: with the pinocchio IK, the clearance step and the compiled plans, run
            an action's steps in one compiled call (:mod:`anthro_stack.control.action_target`);
            False: one call at a time (the same targets, for comparisons).
    """

    def __init__(
        self,
        target: Target,
        config: ControllerConfig,
        kin: ArmKinematics | None = None,
        clip_limit: float = DEFAULT_CLIP_LIMIT,
        raw: bool = False,
        action_mode: str = "clip",
        gripper_blocked: bool = False,
        compiled_ticks: bool = True,
        compiled_plans: bool | None = None,
        compiled_act: bool = True,
    ) -> None:
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode={action_mode!r}; valid: {', '.join(ACTION_MODES)}")
        self.action_mode = action_mode
        self.gripper_blocked = gripper_blocked
        self.compiled_ticks = compiled_ticks
        self.target = target
        self.config = config
        self.kin = kin if kin is not None else ArmKinematics()
        self.raw = raw
        self.dt = target.dt
        self.limits = stream_limits(config)
        self.guard = SafetyGuard(target, self.limits, config.guard, rate_limit=not raw)
        self.joint_lower, self.joint_upper = joint_target_bounds(config)
        self.grip_range = (float(self.joint_lower[N_ARM]), float(self.joint_upper[N_ARM]))
        # Ruckig plans inside the guard's bounds (PLANNING_FRACTION), so the guard only steps
        # in near position limits or on a stop.
        fv, fa, fj = PLANNING_FRACTION
        self.trajectory = OnlineTrajectory(
            self.dt,
            fv * np.array(config.limits.max_velocity),
            fa * np.array(config.limits.max_acceleration),
            fj * np.array(config.limits.max_jerk),
            compiled=compiled_plans,
        )
        self.R_hand = hand_down_rotation(config.ik.hand_pitch, config.ik.hand_yaw)
        self.ik_options = IKOptions.from_config(config.ik)
        if self.ik_options.backend in ("auto", "placo"):
            # PlaCo's robot model loads in ~30 ms: now, not inside the control loop on the
            # first target the first backend cannot reach.
            _ = self.kin._placo
        self.clearance = (
            Clearance(self.kin.chain, config.clearance, hand_free=not gripper_blocked)
            if config.clearance.enabled and not raw
            else None
        )
        self._task_weights = np.array([1.0] * 3 + [config.ik.orientation_weight] * 3)
        self.ws_lower = np.array(config.workspace.lower, dtype=np.float64)
        self.ws_upper = np.array(config.workspace.upper, dtype=np.float64)
        self.clip_limit = DEFAULT_CLIP_LIMIT
        self.set_clip_limit(clip_limit)
        self.joint_target = np.zeros(len(JOINTS))
        n = len(JOINTS)
        #: what the guard last wrote (the stream's state; its start state before the first tick)
        self.written = JointCommand(np.zeros(n), np.zeros(n), np.zeros(n), 0.0)
        self.refused_actions = 0
        #: the last command's clearance floors (what keeps off the object stays off it)
        self._keepout: Keepout | None = None
        #: :func:`action_target`'s constants, where this setting has the one compiled call
        self._action_model: Bundle | None = None
        if (
            compiled_act
            and self.clearance is not None
            and self.trajectory.compiled
            and self.ik_options.backend == "pinocchio"
        ):
            self._action_model = self._compiled_model(self.clearance)
        elif self.clearance is not None and self.trajectory.compiled and not pull_back.overloads:
            # compile (or load) the plan check now, not inside the control loop
            planner, state, plans = self.trajectory.scratch_plans()
            q = state[0].copy()
            pull_back(planner, state, plans, q, q.copy(), 1.0, 1, 1, self.clearance.path_args(0.0))
        #: ticks on which the trajectory planner failed and the guard's stop took over
        self.planner_failures = 0
        self.last_planner_error = ""

    def _compiled_model(self, clearance: Clearance) -> Bundle:
        """:func:`action_target`'s constants (one bundle: one argument to dispatch), its
        kernels compiled (or loaded) now, not inside the control loop."""
        cfg = self.config.clearance
        model = Bundle((
            *self.kin.chain.arrays, self.ws_lower, self.ws_upper, self.grip_range[0],
            self.grip_range[1], self.joint_lower, self.joint_upper, self.R_hand,
            seeded_args(self.kin, self.ik_options), self._task_weights, clearance.start_args,
            clearance.step_args,
            (clearance.path_model, float(cfg.path_step), PATH_CHECK_STRIDE, cfg.path_bisections),
        ))  # fmt: skip
        if not action_target.overloads:  # (.signatures: ~5 us a call)
            planner, state, plans = self.trajectory.scratch_plans()
            q = state[0].copy()
            action_target(
                np.zeros(4), True, 0.0, False, q, q.copy(), clearance.object_args(None), False,
                clearance.no_object, planner, state, plans, model, np.empty(q.size),
                np.empty(3),
            )  # fmt: skip
        return model

    def set_clip_limit(self, limit: float) -> None:
        """Action Clip Scaling: the clip limit [m per step] (changed between episodes)."""
        self.clip_limit = check_clip_limit(limit)

    def start(self) -> None:
        """Enable the target and start the stream at the measured state (no jump)."""
        self.written = self.guard.start()
        self._keepout = None
        self.trajectory.reset(self.written.position)
        self.joint_target = self.written.position.copy()
        data = self.target.stream() if self._action_model is not None else None
        if data is not None:
            stream_type = typeof(data)  # (a Bundle's: its own attribute, no typing)
            if not any(sig[0] == stream_type for sig in _read_action_target.overloads):
                # compile (or load) the read and the action's call for this target's stream
                # now, not on the first action (typed from the arguments; nothing is run)
                args = (data, *self._action_args(np.zeros(4), np.empty(len(JOINTS)), None))
                _read_action_target.compile(tuple(typeof(x) for x in args))

    def _continue_from_written(self) -> None:
        w = self.written
        self.trajectory.reset(w.position, w.velocity, w.acceleration)

    def hand_position(self, q: np.ndarray) -> np.ndarray:
        """Position of ``ee`` [m] for joint positions ``q`` (8 or 7 entries)."""
        return self.kin.frame_position(np.asarray(q[:N_ARM], dtype=float))

    def act(self, action: np.ndarray, obj: ObjectBox | None = None) -> StepReport:
        """Take one policy action ``[dx, dy, dz, dgrip]`` (see module docstring, step 1);
        ``obj``: the task's object where the robot perceives it, which the hand keeps off from
        above (``[clearance] object_links``)."""
        a = np.array(action, dtype=np.float64)  # (a writable copy: see measured below)
        if a.shape != (4,) or not all(map(math.isfinite, a.tolist())):
            # Refused: no feed for the watchdog, the arm stops and holds.
            self.refused_actions += 1
            self._continue_from_written()
            self.trajectory.stop()
            self.joint_target = self.written.position.copy()
            return StepReport(status=Status.HOLD_STALE_COMMAND, refused=True)
        measured = None
        if self._action_model is not None:
            report, measured = self._act_compiled(a, obj)
            if report is not None:
                return report
        if measured is None:
            # (writable float64 copies whatever the caller and the target pass: the compiled
            # call's one type, loaded when the layer is built)
            measured = np.array(self.target.read_state().position, dtype=np.float64)
        return self._act_steps(a, measured, obj)

    def _act_steps(self, a: np.ndarray, measured: np.ndarray, obj: ObjectBox | None) -> StepReport:
        """:meth:`act`'s steps one call at a time (any setting)."""
        hand_target = np.empty(3)
        clipped, clamped, grip_target = bound_action(
            a, self.action_mode == "scale", self.clip_limit, self.gripper_blocked,
            self.hand_position(measured), float(measured[N_ARM]), self.ws_lower, self.ws_upper,
            self.grip_range[0], self.grip_range[1], hand_target,
        )  # fmt: skip
        # Warm start from the last joint target: the IK's previous answer for a nearby target.
        result = solve_ik(
            self.kin, self.joint_target[:N_ARM], hand_target, self.R_hand, self.ik_options
        )
        q_target = np.empty(N_ARM + 1)
        q_target[:N_ARM] = result.q
        q_target[N_ARM] = grip_target
        np.minimum(
            np.maximum(q_target, self.joint_lower, out=q_target), self.joint_upper, out=q_target
        )
        clearance_clamped = False
        if self.clearance is not None:
            clearance_clamped = self._keep_clear(q_target, obj)
        return self._commit(
            q_target, hand_target, grip_target, result.position_error, result.converged,
            clipped, clamped, clearance_clamped,
        )  # fmt: skip

    def _action_args(
        self, a: np.ndarray, measured: np.ndarray, obj: ObjectBox | None
    ) -> tuple[Any, ...]:
        """:func:`action_target`'s arguments for action ``a`` at joints ``measured`` (the out
        arrays for the joint and hand targets last)."""
        clearance = self.clearance
        assert clearance is not None and self._action_model is not None
        known, last = clearance.previous_args(self._keepout)
        planner, state, plans = self.trajectory.scratch_plans()
        return (
            a, self.action_mode == "scale", self.clip_limit, self.gripper_blocked, measured,
            self.joint_target, clearance.object_args(obj), known, last, planner, state, plans,
            self._action_model, np.empty(N_ARM + 1), np.empty(3),
        )  # fmt: skip

    def _act_compiled(
        self, a: np.ndarray, obj: ObjectBox | None
    ) -> tuple[StepReport | None, np.ndarray | None]:
        """:meth:`act`'s steps in one compiled call (:mod:`anthro_stack.control.action_target`),
        the joints read in it where the target streams (:meth:`Target.stream`), else by
        :meth:`Target.read_state` first. Returns (the report, the joints it read): no report
        where the IK's input is invalid (the step-by-step path raises its error), and no
        joints either where the compiled read did not answer."""
        clearance = self.clearance
        assert clearance is not None
        data = self.target.stream()
        if data is not None:
            measured = np.empty(len(JOINTS))  # (read into by the call)
            args = self._action_args(a, measured, obj)
            result = _read_action_target(data, *args)
            if result[0] == READ_FAILED:
                return None, None
        else:
            measured = np.array(self.target.read_state().position, dtype=np.float64)
            args = self._action_args(a, measured, obj)
            result = action_target(*args)
        q_target, hand_target = args[-2:]
        (made, clipped, clamped, converged, error, clearance_clamped, kept, kept_off, box, above,
         boxes_above, grip_target) = result  # fmt: skip
        if made != MADE:
            return None, measured
        self._keepout = Keepout(box, above, boxes_above) if kept_off else clearance.no_object
        if kept >= 0:
            self.trajectory.keep_scratch(kept, q_target)
        report = self._commit(
            q_target, hand_target, grip_target, error, converged, clipped, clamped,
            clearance_clamped,
        )  # fmt: skip
        return report, measured

    def _commit(
        self,
        q_target: np.ndarray,
        hand_target: np.ndarray,
        grip_target: float,
        ik_error: float,
        converged: bool,
        clipped: bool,
        clamped: bool,
        clearance_clamped: bool,
    ) -> StepReport:
        """The joint target to the trajectory, the watchdog fed, the action's report."""
        if not converged:
            status = Status.UNREACHABLE
        elif clipped or clamped or clearance_clamped:
            status = Status.CLAMPED
        else:
            status = Status.OK
        self.trajectory.set_target(q_target)
        self.joint_target = q_target
        self.guard.feed()
        return StepReport(
            status, hand_target, grip_target, ik_error, clipped, clamped, clearance_clamped
        )

    def _keep_clear(self, q_target: np.ndarray, obj: ObjectBox | None) -> bool:
        """The clearance step on ``q_target`` (8 joints, in place): the QP moves the arm joints
        clear of the table and of ``obj`` from above, then a target whose jerk-limited plan
        from the current state would cross a floor is pulled back towards the previous target
        (whose plan was checked to its end). Returns whether anything changed."""
        clearance = self.clearance
        assert clearance is not None
        cfg = clearance.config
        start = self.trajectory.position
        start_height, keepout = clearance.start(start[:N_ARM], start[N_ARM], obj, self._keepout)
        self._keepout = keepout
        hand = float(q_target[N_ARM])
        arm = q_target[:N_ARM]
        changed = False
        if clearance.violation(arm, hand, keepout) > cfg.tolerance:
            J = self.kin.chain.jacobian(arm) * self._task_weights[:, None]
            arm, _ = clearance.project(
                arm, hand, J, self.joint_lower[:N_ARM], self.joint_upper[:N_ARM], keepout
            )
            q_target[:N_ARM] = arm
            changed = True

        if self.trajectory.compiled:
            planner, state, plans = self.trajectory.scratch_plans()
            moved, kept = pull_back(
                planner, state, plans, q_target, self.joint_target, cfg.path_step,
                PATH_CHECK_STRIDE, cfg.path_bisections,
                clearance.path_args(start_height, keepout),
            )  # fmt: skip
            if kept >= 0:
                self.trajectory.keep_scratch(kept, q_target)
            return changed or moved

        def clear(q: np.ndarray) -> bool:
            # every sample of the plan clear, checked in two passes (a plan that crosses a
            # floor mostly shows it in the first, and the second is never sampled)
            try:
                passes = self.trajectory.preview_passes(q, cfg.path_step, PATH_CHECK_STRIDE)
            except TrajectoryError:
                return False
            return all(clearance.path_clear(plan, start_height, keepout) for plan in passes)

        if not clear(q_target):
            # Fall back towards the previous target: its plan was checked to the end, so the
            # arm always has a clear way to rest (stopping where it is may not be: momentum).
            previous = self.joint_target
            lo, hi = 0.0, 1.0
            for _ in range(cfg.path_bisections):
                mid = 0.5 * (lo + hi)
                if clear(previous + mid * (q_target - previous)):
                    lo = mid
                else:
                    hi = mid
            q_target[:] = previous + lo * (q_target - previous)
            changed = True
        return changed

    def tick(self) -> Status:
        """One control period: sample the trajectory and let the guard write it.

        Never raises on a planner failure: if Ruckig refuses its input (it can, for states
        inside every limit), the guard writes its own jerk-limited stop for this tick, the
        trajectory continues from what the guard wrote (a stop), and the next :meth:`act`
        plans again from there. The tick reports :attr:`Status.PLANNER_STOP`."""
        planner_failed = False
        wish: np.ndarray | None
        if self.raw:
            wish = self.joint_target
        else:
            try:
                wish = self.trajectory.step_position()
            except TrajectoryError as exc:
                wish, planner_failed = None, True
                self.planner_failures += 1
                self.last_planner_error = str(exc)
        tick = self.guard.tick(wish)
        self.written, status = tick.command, tick.status
        if (tick.modified or planner_failed) and not self.raw:
            # The guard overrode the trajectory (a limit, or a stop): continue from what it
            # wrote, so the next action starts from the real command state.
            self._continue_from_written()
            if planner_failed or status >= Status.HOLD_STALE_COMMAND:
                self.trajectory.stop()
        if planner_failed and status < Status.PLANNER_STOP:
            status = Status.PLANNER_STOP
        return status

    def step(self, action: np.ndarray, obj: ObjectBox | None = None) -> StepReport:
        """``act`` then one policy period of ticks; the report carries the worst status.

        Where the guard can stream (:meth:`SafetyGuard.stream`: a target with compiled I/O),
        the ticks go to it in one compiled call, the plan's first included (it is the plan
        the clearance step previewed, or Ruckig's calculation in :meth:`OnlineTrajectory.samples`);
        a tick the guard would change, and every tick after a planner failure, run as
        :meth:`tick`. The written stream is the same bit for bit."""
        report = self.act(action, obj)
        worst = report.status
        ticks = self.config.rates.ticks_per_action
        done = 0
        stream = self.compiled_ticks and not self.raw and self.guard.can_stream()
        while done < ticks:
            if stream:
                streamed, status = self._stream_ticks(ticks - done)
                done += streamed
                worst = max(worst, status)
                if done == ticks:
                    break
            worst = max(worst, self.tick())
            done += 1
        report.status = Status(worst)
        return report

    def _stream_ticks(self, count: int) -> tuple[int, Status]:
        """Up to ``count`` ticks through the guard's compiled stream, sampled from the
        trajectory's plan (planned first if the target changed); returns (ticks done, their
        worst status)."""
        wishes = self.trajectory.samples(count)
        if wishes is None:
            return 0, Status.OK
        streamed = self.guard.stream(wishes)
        if streamed.command is not None:
            self.trajectory.advance(streamed.ticks)
            self.written = streamed.command
        return streamed.ticks, streamed.status

    def estop(self) -> None:
        self.guard.estop()

    def reset_estop(self) -> bool:
        """Clear a latched e-stop/fault; motion resumes from the held state with the next act."""
        ok = self.guard.reset()
        if ok:
            # (a reset may restart the stream where the arm is, if it was pushed away)
            self.written = self.guard.stream_state()
            self._continue_from_written()
            self.joint_target = self.written.position.copy()
        return ok
