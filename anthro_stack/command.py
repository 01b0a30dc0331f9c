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
   perceives it), and shortened where its jerk-limited path would cross
   (:meth:`CommandLayer._keep_clear`; reported as ``StepReport.clearance_clamped``). The path
   checked is Ruckig's plan from the trajectory's current state
   (:meth:`~anthro_stack.control.trajectory.OnlineTrajectory.preview_passes`), the motion the
   ticks then run.

4. Per control tick (:meth:`CommandLayer.tick`): **Ruckig**'s online update advances the
   jerk-limited trajectory to those targets by one period and the **safety guard**
   (:meth:`~anthro_stack.safety.guard.SafetyGuard.tick`: its checks and rate limiter in one
   compiled call) writes it to the target. Every target (PyBullet, kinematic, CAN) is driven
   this way, tick by tick.

``raw=True`` is the paper's path, for comparison only: the IK solution goes straight to the
target as the position command of every tick (no Ruckig; the guard checks only finiteness and
position bounds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from anthro_stack.config import ACTION_MODES, DEFAULT_CLIP_LIMIT, ControllerConfig, check_clip_limit
from anthro_stack.control.clearance import Clearance, Keepout, ObjectBox
from anthro_stack.control.ik import ArmKinematics, solve_ik
from anthro_stack.control.trajectory import OnlineTrajectory, TrajectoryError
from anthro_stack.robot import joint_table
from anthro_stack.safety.guard import SafetyGuard
from anthro_stack.safety.limits import StreamLimits
from anthro_stack.targets.base import Target
from anthro_stack.types import JointCommand, Status


def _margins(config: ControllerConfig) -> np.ndarray:
    arm, hand = config.limits.position_margin
    return np.array([arm] * len(config.robot.arm_joints) + [hand])


def joint_target_bounds(config: ControllerConfig) -> tuple[np.ndarray, np.ndarray]:
    """Where the layer keeps its joint targets (the robot's commanded joints): URDF limits
    minus the configured margin."""
    model, names = joint_table(config.robot), config.robot.commanded
    m = _margins(config)
    return model.lower(names) + m, model.upper(names) - m


def start_pose(config: ControllerConfig, hand_closed: bool) -> np.ndarray:
    """The episode's start pose [rad, m]: the arm at the robot's ``home``, the gripper at its
    target bound (closed for a task with the pads blocked, Push; open otherwise)."""
    lower, upper = joint_target_bounds(config)
    return np.array([*config.robot.home, lower[-1] if hand_closed else upper[-1]])


def stream_limits(config: ControllerConfig, guard_margin: float = 0.5) -> StreamLimits:
    """The guard's bounds: URDF position limits minus ``guard_margin`` x the configured margin
    (the layer keeps its own joint targets a full margin inside), and the configured rates
    (``[limits]``: the URDF's velocity limits times ``velocity_factor``, the acceleration
    limits ``acceleration_rate`` times those, the jerk limits ``jerk_rate`` times those)."""
    model, names = joint_table(config.robot), config.robot.commanded
    m = guard_margin * _margins(config)
    return StreamLimits(
        lower=model.lower(names) + m,
        upper=model.upper(names) - m,
        max_velocity=np.array(config.max_velocity),
        max_acceleration=np.array(config.max_acceleration),
        max_jerk=np.array(config.max_jerk),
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
        action_mode: ``"clip"`` (the action is metres) or ``"scale"`` (in [-1, 1], times the
            clip limit; module docstring, step 1): what the caller's actions mean, always said.
        gripper_blocked: the hand stays closed whatever the action's ``dgrip`` (Push).
    """

    def __init__(
        self,
        target: Target,
        config: ControllerConfig,
        kin: ArmKinematics | None = None,
        clip_limit: float = DEFAULT_CLIP_LIMIT,
        raw: bool = False,
        *,
        action_mode: str,
        gripper_blocked: bool = False,
    ) -> None:
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode={action_mode!r}; valid: {', '.join(ACTION_MODES)}")
        self.action_mode = action_mode
        self.gripper_blocked = gripper_blocked
        self.target = target
        self.config = config
        robot = config.robot
        if robot.gripper.kind == "none":
            raise ValueError(f"robot {robot.name!r} has no gripper; the command layer needs one")
        self.kin = kin if kin is not None else ArmKinematics(robot=robot)
        if self.kin.robot != robot:
            raise ValueError(f"kinematics of {self.kin.robot.name!r} for robot {robot.name!r}")
        #: the arm's joints (the commanded vector is these and the gripper's joint)
        self.n_arm = n = len(robot.arm_joints)
        self.raw = raw
        self.dt = target.dt
        self.limits = stream_limits(config)
        self.guard = SafetyGuard(
            target, self.limits, config.guard, rate_limit=not raw, names=robot.commanded
        )
        self.joint_lower, self.joint_upper = joint_target_bounds(config)
        self.grip_range = (float(self.joint_lower[n]), float(self.joint_upper[n]))
        # Ruckig plans inside the guard's bounds (limits.planning_fraction), so the guard only steps
        # in near position limits or on a stop.
        fv, fa, fj = config.limits.planning_fraction
        self.trajectory = OnlineTrajectory(
            self.dt,
            fv * np.array(config.max_velocity),
            fa * np.array(config.max_acceleration),
            fj * np.array(config.max_jerk),
        )
        self.R_hand = robot.orientation.rotation()
        self.ik_options = config.ik
        if self.ik_options.backend in ("auto", "placo"):
            # PlaCo's robot model loads in ~30 ms: now, not inside the control loop on the
            # first target the first backend cannot reach.
            _ = self.kin._placo
        self.clearance = (
            Clearance(self.kin, config.clearance, hand_free=not gripper_blocked)
            if config.clearance.enabled and not raw
            else None
        )
        self._task_weights = np.array([1.0] * 3 + [config.ik.orientation_weight] * 3)
        self.ws_lower = np.array(config.workspace.lower, dtype=np.float64)
        self.ws_upper = np.array(config.workspace.upper, dtype=np.float64)
        self.clip_limit = DEFAULT_CLIP_LIMIT
        self.set_clip_limit(clip_limit)
        self.joint_target = np.zeros(n + 1)
        n += 1
        #: what the guard last wrote (the stream's state; its start state before the first tick)
        self.written = JointCommand(np.zeros(n), np.zeros(n), np.zeros(n), 0.0)
        self.refused_actions = 0
        #: the last command's clearance floors (what keeps off the object stays off it)
        self._keepout: Keepout | None = None
        #: ticks on which the trajectory planner failed and the guard's stop took over
        self.planner_failures = 0
        self.last_planner_error = ""

    def set_clip_limit(self, limit: float) -> None:
        """Action Clip Scaling: the clip limit [m per step] (changed between episodes)."""
        self.clip_limit = check_clip_limit(limit)

    def start(self) -> None:
        """Enable the target and start the stream at the measured state (no jump)."""
        self.written = self.guard.start()
        self._keepout = None
        self.trajectory.reset(self.written.position)
        self.joint_target = self.written.position.copy()

    def _continue_from_written(self) -> None:
        """Continue the trajectory from what the guard wrote. The stream's velocity is its
        backward difference, the velocity half a period before the written point; the planner
        continues from the velocity at the point (else each re-plan starts from a lagged state,
        and a braking arm the guard shapes every other tick brakes at a fraction of its limit)."""
        w, dt = self.written, self.trajectory.dt
        self.trajectory.reset(w.position, w.velocity + 0.5 * dt * w.acceleration, w.acceleration)

    def hand_position(self, q: np.ndarray) -> np.ndarray:
        """Position of the end-effector frame [m] for joint positions ``q`` (the arm's, with or
        without the gripper's after them)."""
        return self.kin.frame_position(np.asarray(q[: self.n_arm], dtype=float))

    def act(self, action: np.ndarray, obj: ObjectBox | None = None) -> StepReport:
        """Take one policy action ``[dx, dy, dz, dgrip]`` (see module docstring, step 1);
        ``obj``: the task's object where the robot perceives it, which the hand keeps off from
        above (``[clearance] object_links``)."""
        a = np.array(action, dtype=np.float64)
        if a.shape != (4,) or not all(map(math.isfinite, a.tolist())):
            # Refused: nothing new is planned and the watchdog is not fed. The arm goes on to
            # the last target, whose whole plan the clearance step checked, and comes to rest
            # there; a stop from where it is could brake through a floor (momentum). The
            # watchdog holds it once no good action has come for guard.command_timeout.
            self.refused_actions += 1
            return StepReport(status=Status.HOLD_STALE_COMMAND, refused=True)
        measured = np.asarray(self.target.read_state().position, dtype=np.float64)
        return self._act_steps(a, measured, obj)

    def _bound(self, a: np.ndarray, measured: np.ndarray) -> tuple[np.ndarray, float, bool, bool]:
        """Steps 1 and 2 (module docstring): the action as metres per step, added to the
        measured hand position and opening, the hand target clamped to the workspace box.
        Returns (hand target [m], grip target [m], whether the action saturated, whether the
        box clamped the target)."""
        lim = self.clip_limit
        bound = 1.0 if self.action_mode == "scale" else lim
        bounded = np.clip(a, -bound, bound)
        delta = bounded * (lim / bound)
        saturated = bounded != a
        if self.gripper_blocked:
            saturated[3] = False
            delta[3] = -lim  # pads stay closed
        wish = self.hand_position(measured) + delta[:3]
        hand_target = np.clip(wish, self.ws_lower, self.ws_upper)
        grip = min(max(float(measured[-1] + delta[3]), self.grip_range[0]), self.grip_range[1])
        return hand_target, grip, bool(saturated.any()), bool((hand_target != wish).any())

    def _act_steps(self, a: np.ndarray, measured: np.ndarray, obj: ObjectBox | None) -> StepReport:
        """:meth:`act`'s steps 1-3 on the measured joints."""
        hand_target, grip_target, clipped, clamped = self._bound(a, measured)
        # Warm start from the last joint target: the IK's previous answer for a nearby target.
        n = self.n_arm
        result = solve_ik(
            self.kin, self.joint_target[:n], hand_target, self.R_hand, self.ik_options
        )
        q_target = np.empty(n + 1)
        q_target[:n] = result.q
        q_target[n] = grip_target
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
        """The clearance step on ``q_target`` (the commanded joints, in place): the QP moves
        the arm joints clear of the table and of ``obj`` from above, then a target whose
        jerk-limited plan from the current state (Ruckig's preview, the plan the online update
        then runs) would
        cross a floor is pulled back by bisection towards the previous target (whose plan was
        checked to its end). Returns whether anything changed."""
        clearance = self.clearance
        assert clearance is not None
        cfg = clearance.config
        start = self.trajectory.position
        n = self.n_arm
        start_height, keepout = clearance.start(start[:n], start[n], obj, self._keepout)
        self._keepout = keepout
        hand = float(q_target[n])
        arm = q_target[:n]
        changed = False
        if clearance.violation(arm, hand, keepout) > cfg.tolerance:
            J = self.kin.chain.jacobian(arm) * self._task_weights[:, None]
            arm, _ = clearance.project(
                arm, hand, J, self.joint_lower[:n], self.joint_upper[:n], keepout
            )
            q_target[:n] = arm
            changed = True

        def clear(q: np.ndarray) -> bool:
            # every sample of the plan clear, checked in two passes (a plan that crosses a
            # floor mostly shows it in the first, and the second is never sampled)
            try:
                passes = self.trajectory.preview_passes(q, cfg.path_step, cfg.path_check_stride)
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
        """One control period: advance the trajectory (Ruckig's online update) and let the
        guard write it (:meth:`SafetyGuard.tick`, the only per-tick path to the target).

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
        """``act`` then one policy period of :meth:`tick`; the report carries the worst
        status."""
        report = self.act(action, obj)
        worst = report.status
        for _ in range(self.config.rates.ticks_per_action):
            worst = max(worst, self.tick())
        report.status = Status(worst)
        return report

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
