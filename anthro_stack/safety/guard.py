"""The safety guard: the only code that writes to a :class:`~anthro_stack.targets.Target`.

Every control tick the guard gets the wished-for joint positions and writes one command. Before
writing it checks, in order of severity:

1. **E-stop** (latched by :meth:`estop`): controlled stop within limits, then hold; cleared only
   by :meth:`reset`.
2. **Feedback** (latched): a state older than ``feedback_timeout``, a non-finite state, a position
   further than ``feedback_position_margin`` outside the position bounds (it cannot be true: the
   stream never goes there), a position further than ``max_tracking_error`` from the last
   written command (the collision/following-error reflex: a collision, a blocked joint, a motor
   moved by something else) or a fault reported by the target -> stop and hold
   (``FAULT_FEEDBACK``); cleared by :meth:`reset` once feedback is good (if the arm is then
   further than ``max_tracking_error`` from the held command, the stream restarts where it is).
3. **Watchdog**: no :meth:`feed` (a new policy action) for longer than ``command_timeout`` ->
   stop and hold until the next feed.
4. **Refused input**: a non-finite or mis-shaped wish -> stop and hold for this tick (counted).

Then the wish goes through :func:`~anthro_stack.safety.limits.limit_rate`, which keeps the
written stream inside the position bounds and the per-tick velocity, acceleration and jerk
bounds. The stream starts at the measured position at rest (:meth:`start`), so there is no jump
at start. "Stop" means a jerk-limited deceleration to rest followed by a hold: the guard keeps
writing the held position every tick (motor firmware goes limp without commands).

``rate_limit=False`` is the paper's raw path for comparisons only: finiteness and position
bounds are still enforced, the rate bounds are not.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from anthro_stack.config import GuardConfig
from anthro_stack.robot import JOINTS
from anthro_stack.safety.limits import (
    FRACTIONS,
    StreamLimits,
    all_finite,
    check_feedback,
    check_tracking,
    limit_rate,
    limit_rate_kernel,
)
from anthro_stack.targets.base import Target, TargetError
from anthro_stack.types import JointCommand, JointState, Status

_NONE = np.zeros(0)


@dataclass(frozen=True, slots=True)
class GuardTick:
    """What one :meth:`SafetyGuard.tick` did.

    Attributes:
        status: the tick's status.
        command: the command written (attempted, if the write failed): the stream's state.
        modified: the guard changed the wish (a limit, a stop or a hold).
    """

    status: Status
    command: JointCommand
    modified: bool


@dataclass
class GuardCounters:
    """What the guard did since start (for logs and tests)."""

    ticks: int = 0
    modified_ticks: int = 0
    refused_inputs: int = 0
    stale_command_ticks: int = 0
    events: list[tuple[float, str]] = field(default_factory=list)


class SafetyGuard:
    """Writes commands to ``target`` within ``limits``; see the module docstring.

    Args:
        target: the robot. limits: bounds of the written stream. config: timeouts.
        rate_limit: False only for the paper's raw comparison path.
    """

    def __init__(
        self, target: Target, limits: StreamLimits, config: GuardConfig, rate_limit: bool = True
    ) -> None:
        self.target = target
        self.limits = limits
        self.config = config
        self.dt = target.dt
        self.rate_limit = rate_limit
        self.n = len(limits.lower)
        # Load the compiled limiter now, not on the first tick: that tick comes right after
        # the motors are enabled, where a stall of tens of ms trips their command timeout.
        mid = (limits.lower + limits.upper) / 2.0
        zero = np.zeros(self.n)
        limit_rate(mid, zero, zero, mid, limits, self.dt, config.tolerance)
        limit_rate(mid, zero, zero, None, limits, self.dt, config.tolerance)
        all_finite(mid, zero)
        arm, hand = config.feedback_position_margin
        margin = np.array([arm] * (self.n - 1) + [hand])
        self.plausible_lower = limits.lower - margin
        self.plausible_upper = limits.upper + margin
        check_feedback(mid, self.plausible_lower, self.plausible_upper)
        arm, hand = config.max_tracking_error
        self.max_tracking_error = np.array([arm] * (self.n - 1) + [hand])
        check_tracking(mid, mid, self.max_tracking_error)
        self.q = np.zeros(self.n)
        self.v = np.zeros(self.n)
        self.a = np.zeros(self.n)
        self.started = False
        self.estopped = False
        self.fault: str | None = None
        self.last_feed = -np.inf
        self.last_modified = False
        self.counters = GuardCounters()

    # --- lifecycle ------------------------------------------------------------------------
    def start(self) -> JointCommand:
        """Enable the target and begin the stream at the measured position, at rest; returns
        that starting state of the stream (nothing written yet)."""
        self.target.enable()
        state = self.target.read_state()
        if not (np.isfinite(state.position).all() and state.position.shape == (self.n,)):
            self.target.disable()
            raise TargetError(f"cannot start: measured state is not finite: {state.position}")
        self.q = np.clip(state.position, self.limits.lower, self.limits.upper)
        self.v = np.zeros(self.n)
        self.a = np.zeros(self.n)
        self.started = True
        self.last_feed = self.target.now()
        self._event("start")
        return JointCommand(self.q, self.v, self.a, self.last_feed)

    def feed(self) -> None:
        """A new policy action arrived (feeds the watchdog)."""
        self.last_feed = self.target.now()

    def estop(self) -> None:
        """Latch the emergency stop (controlled stop, then hold, until :meth:`reset`)."""
        if not self.estopped:
            self.estopped = True
            self._event("estop")

    def reset(self) -> bool:
        """Clear a latched e-stop or feedback fault; refused while feedback is still bad."""
        problem = self._feedback_problem()
        measured = np.ascontiguousarray(self.target.read_state().position, dtype=np.float64)
        if problem is None:
            problem = self._check_plausible(measured)
        if problem is not None:
            self._event(f"reset refused: {problem}")
            return False
        if check_tracking(measured, self.q, self.max_tracking_error) >= 0:
            # The arm is not where the held command is (it was pushed, or blocked): restart
            # the stream where it is, at rest, instead of pulling it back at full effort.
            self.q = np.clip(measured, self.limits.lower, self.limits.upper)
            self.v = np.zeros(self.n)
            self.a = np.zeros(self.n)
            self._event("reset: stream restarted at the measured position")
        self.estopped = False
        self.fault = None
        self.last_feed = self.target.now()
        self._event("reset")
        return True

    def stream_state(self) -> JointCommand:
        """The stream's state: what the guard last wrote, or where it (re)starts the stream
        (after :meth:`start`, or a :meth:`reset` that restarted it at the measured position)."""
        return JointCommand(self.q, self.v, self.a, self.target.now())

    # --- the tick ---------------------------------------------------------------------------
    def tick(self, q_desired: np.ndarray | None) -> GuardTick:
        """Write one command towards ``q_desired`` (None: hold); returns what it wrote."""
        # Runs every control tick: plain branches and one compiled limiter call, no numpy
        # temporaries (each costs ~1-3 us, and a tick has ~40 us to spend).
        if not self.started:
            raise RuntimeError("SafetyGuard.tick before start()")
        target = self.target
        now = target.now()
        status = Status.OK
        if self.fault is None:
            state = target.read_state()
            problem = self._feedback_problem(state, now)
            if problem is None:
                position = np.ascontiguousarray(state.position, dtype=np.float64)
                problem = self._check_plausible(position)
                if problem is None:
                    problem = self._check_tracking(position)
            if problem is not None:
                self.fault = problem
                self._event(f"fault: {problem}")
        wish: np.ndarray | None = None
        if self.estopped:
            status = Status.ESTOP
        elif self.fault is not None:
            status = Status.FAULT_FEEDBACK
        elif now - self.last_feed > self.config.command_timeout:
            status = Status.HOLD_STALE_COMMAND
            self.counters.stale_command_ticks += 1
        elif q_desired is not None:
            wish = np.ascontiguousarray(q_desired, dtype=np.float64)
            if wish.shape != (self.n,) or not all_finite(wish, _NONE):
                self.counters.refused_inputs += 1
                status = Status.HOLD_STALE_COMMAND
                wish = None
        if self.rate_limit:
            q, v, a, modified = limit_rate_kernel(
                self.q,
                self.v,
                self.a,
                self.q if wish is None else wish,
                wish is None,
                self.limits.packed,
                FRACTIONS,
                self.dt,
                self.config.tolerance,
            )
            self.last_modified = modified
        else:
            q = self.q if wish is None else np.clip(wish, self.limits.lower, self.limits.upper)
            v = (q - self.q) / self.dt
            a = (v - self.v) / self.dt
            self.last_modified = wish is None or bool(np.any(q != wish))
        if self.last_modified and wish is not None:
            self.counters.modified_ticks += 1
            if status < Status.CLAMPED:
                status = Status.CLAMPED
        # q, v, a are new arrays every tick and never changed in place afterwards, so the
        # command can hold them without copies.
        self.q, self.v, self.a = q, v, a
        self.counters.ticks += 1
        command = JointCommand(q, v, a, now)
        try:
            target.write(command)
        except TargetError as exc:
            # A failed send is a fault like stale feedback: latch it, keep trying to write the
            # stopping stream on the next ticks (the bus may recover), report it.
            if self.fault is None:
                self.fault = f"write failed: {exc}"
                self._event(f"fault: {self.fault}")
            status = Status.FAULT_FEEDBACK
        return GuardTick(status, command, self.last_modified)

    # --- helpers ----------------------------------------------------------------------------
    def _feedback_problem(
        self, state: JointState | None = None, now: float | None = None
    ) -> str | None:
        """What is wrong with the target's feedback (``state`` read at ``now``; default: read
        it here), or None."""
        if state is None:
            state = self.target.read_state()
        age = (self.target.now() if now is None else now) - state.timestamp
        if age > self.config.feedback_timeout:
            return f"feedback stale ({age:.3f} s > {self.config.feedback_timeout} s)"
        if not all_finite(
            np.ascontiguousarray(state.position, dtype=np.float64),
            np.ascontiguousarray(state.velocity, dtype=np.float64),
        ):
            return "feedback not finite"
        faults = self.target.faults()
        if faults:
            return "target fault: " + "; ".join(faults)
        return None

    def _check_plausible(self, position: np.ndarray) -> str | None:
        """None if a finite measured position (contiguous float64) can be true, else the
        fault's message."""
        j = check_feedback(position, self.plausible_lower, self.plausible_upper)
        if j < 0:
            return None
        name = JOINTS[j] if self.n == len(JOINTS) else f"joint {j}"
        return (
            f"implausible feedback: {name} measured at {float(position[j]):.4f}, outside "
            f"[{self.plausible_lower[j]:.4f}, {self.plausible_upper[j]:.4f}] (the position "
            "bounds plus guard.feedback_position_margin)"
        )

    def _check_tracking(self, position: np.ndarray) -> str | None:
        """None if the measured position (contiguous float64) follows the last written
        command, else the fault's message."""
        j = check_tracking(position, self.q, self.max_tracking_error)
        if j < 0:
            return None
        name = JOINTS[j] if self.n == len(JOINTS) else f"joint {j}"
        error = float(position[j] - self.q[j])
        return (
            f"tracking error: {name} measured at {float(position[j]):.4f}, {error:+.4f} from "
            f"its command {float(self.q[j]):.4f} (more than guard.max_tracking_error "
            f"{self.max_tracking_error[j]}: a collision or a blocked joint)"
        )

    def _event(self, what: str) -> None:
        self.counters.events.append((self.target.now(), what))

    @property
    def at_rest(self) -> bool:
        return bool(np.all(np.abs(self.v) < 1e-9) and np.all(np.abs(self.a) < 1e-6))
