"""The safety guard: the only code that writes to a :class:`~anthro_stack.targets.Target`.

Every control tick the guard gets the wished-for joint positions and writes one command. Before
writing it checks, in order of severity:

1. **E-stop** (latched by :meth:`estop`): controlled stop within limits, then hold; cleared only
   by :meth:`reset`.
2. **Feedback** (latched), judged in this order: a state older than ``feedback_timeout``, a
   fault reported by the target, a state of the wrong shape or not finite, a position further
   than ``feedback_position_margin`` outside the position bounds (it cannot be true: the stream
   never goes there), a position further than ``max_tracking_error`` from the last written
   command (the collision/following-error reflex: a collision, a blocked joint, a motor moved by
   something else) -> stop and hold (``FAULT_FEEDBACK``); cleared by :meth:`reset` once feedback
   is good (if the arm is then further than ``max_tracking_error`` from the held command, the
   stream restarts where it is).
3. **Watchdog**: no :meth:`feed` (a new policy action) for longer than ``command_timeout`` ->
   stop and hold until the next feed.
4. **Refused input**: a non-finite or mis-shaped wish -> stop and hold for this tick (counted).

Then the wish goes through the rate limiter (:func:`~anthro_stack.safety.limits.limit_rate`;
per tick the checks and the limiter are one compiled call,
:func:`~anthro_stack.safety.limits.guard_kernel`), which keeps the
written stream inside the position bounds and the per-tick velocity, acceleration and jerk
bounds. The stream starts at the measured position at rest (:meth:`start`), so there is no jump
at start. "Stop" means a jerk-limited deceleration to rest followed by a hold: the guard keeps
writing the held position every tick (motor firmware goes limp without commands).

``rate_limit=False`` is the paper's raw path for comparisons only: finiteness and position
bounds are still enforced, the rate bounds are not.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from anthro_stack.config import GuardConfig
from anthro_stack.safety.limits import (
    FEEDBACK_IMPLAUSIBLE,
    FEEDBACK_NOT_FINITE,
    FEEDBACK_OK,
    Feedback,
    GuardModel,
    StreamLimits,
    StreamState,
    check_tracking,
    feedback_verdict,
    guard_kernel,
)
from anthro_stack.targets.base import Target, TargetError
from anthro_stack.types import JointCommand, Status

_NONE = np.zeros(0)


class GuardTick(NamedTuple):
    """What one :meth:`SafetyGuard.tick` did (a NamedTuple, like the per-tick value types of
    :mod:`anthro_stack.types`).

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
        rate_limit: False only for the paper's raw comparison path (no rate limits and no
            tracking reflex; feedback is still checked for finiteness and plausible bounds).
        names: the joints' names, for fault messages.
    """

    def __init__(
        self,
        target: Target,
        limits: StreamLimits,
        config: GuardConfig,
        rate_limit: bool = True,
        names: tuple[str, ...] = (),
    ) -> None:
        self.target = target
        #: the joints' names, for fault messages ("joint i" where not given)
        self.names = names
        self.limits = limits
        self.config = config
        self.dt = target.dt
        self.rate_limit = rate_limit
        self.n = len(limits.lower)
        # Load the compiled limiter now, not on the first tick: that tick comes right after
        # the motors are enabled, where a stall of tens of ms trips their command timeout.
        mid = (limits.lower + limits.upper) / 2.0
        zero = np.zeros(self.n)
        arm, hand = config.feedback_position_margin
        margin = np.array([arm] * (self.n - 1) + [hand])
        self.plausible_lower = limits.lower - margin
        self.plausible_upper = limits.upper + margin
        arm, hand = config.max_tracking_error
        # The tracking reflex judges a rate-limited stream, which the motors can follow. The raw
        # path streams each IK solution as one jump, so the command leads the measured state by
        # the whole step by design: there the reflex would stop the arm on its first action.
        self.max_tracking_error = (
            np.array([arm] * (self.n - 1) + [hand]) if rate_limit else np.full(self.n, np.inf)
        )
        #: the per-tick kernel's model (:func:`~anthro_stack.safety.limits.guard_kernel`)
        self.model = GuardModel(
            limits.limiter(self.dt, config.tolerance), self.plausible_lower,
            self.plausible_upper, self.max_tracking_error, rate_limit,
        )  # fmt: skip
        for stop in (False, True):
            state = StreamState(mid, zero, zero)
            guard_kernel(self.model, state, Feedback(mid, zero, True), mid, stop)
        self.q = np.zeros(self.n)
        self.v = np.zeros(self.n)
        self.a = np.zeros(self.n)
        self.started = False
        self.estopped = False
        self.fault: str | None = None
        self.last_feed = -np.inf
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
        problem, measured, velocity = self._read_feedback(self.target.now())
        if problem is None:
            # (the measured position as the tracking reference: tracking is judged below)
            verdict, joint = feedback_verdict(
                measured,
                measured,
                velocity,
                self.plausible_lower,
                self.plausible_upper,
                self.max_tracking_error,
            )
            if verdict != FEEDBACK_OK:
                problem = self._verdict_message(verdict, joint, measured)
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
        # Runs every control tick: plain branches and one compiled call (the checks and the
        # limiter, :func:`guard_kernel`), no numpy temporaries (each costs ~1-3 us, and the
        # whole tick outside the physics has ~12 us to spend).
        if not self.started:
            raise RuntimeError("SafetyGuard.tick before start()")
        target = self.target
        now = target.now()
        status = Status.OK
        check = False
        measured_q = measured_v = _NONE
        if self.fault is None:
            problem, measured_q, measured_v = self._read_feedback(now)
            if problem is None:
                check = True
            else:
                self._latch(problem)
        wish = self.q
        stop = True
        stale = misshaped = False  # counted below unless this tick's feedback faults
        if self.estopped:
            status = Status.ESTOP
        elif self.fault is not None:
            status = Status.FAULT_FEEDBACK
        elif now - self.last_feed > self.config.command_timeout:
            status = Status.HOLD_STALE_COMMAND
            stale = True
        elif q_desired is not None:
            wish = np.array(q_desired, dtype=np.float64)  # (writable: as measured_q)
            if wish.shape == (self.n,):
                stop = False
            else:
                status = Status.HOLD_STALE_COMMAND
                misshaped = True
                wish = self.q
        step = guard_kernel(
            self.model,
            StreamState(self.q, self.v, self.a),
            Feedback(measured_q, measured_v, check),
            wish,
            stop,
        )
        (q, v, a), modified, verdict, joint, refused = step
        if verdict != FEEDBACK_OK:
            self._latch(self._verdict_message(verdict, joint, measured_q))
            status = Status.FAULT_FEEDBACK if not self.estopped else status
        elif stale:
            self.counters.stale_command_ticks += 1
        elif refused or misshaped:
            self.counters.refused_inputs += 1
            status = Status.HOLD_STALE_COMMAND
        elif modified and not stop:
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
                self._latch(f"write failed: {exc}")
            status = Status.FAULT_FEEDBACK
        return GuardTick(status, command, modified)

    # --- helpers ----------------------------------------------------------------------------
    def _read_feedback(self, now: float) -> tuple[str | None, np.ndarray, np.ndarray]:
        """The target's feedback at ``now`` as float64 copies (position, velocity), and
        what is wrong with it before its values are judged (too old, a fault the target
        reports, a wrong shape), or None."""
        state = self.target.read_state()
        age = now - state.timestamp
        if age > self.config.feedback_timeout:
            return f"feedback stale ({age:.3f} s > {self.config.feedback_timeout} s)", _NONE, _NONE
        faults = self.target.faults()
        if faults:
            return "target fault: " + "; ".join(faults), _NONE, _NONE
        # (writable copies whatever the target returns: the compiled limiter's one type)
        measured_q = np.array(state.position, dtype=np.float64)
        measured_v = np.array(state.velocity, dtype=np.float64)
        if not measured_q.shape == measured_v.shape == (self.n,):
            return f"feedback has shape {measured_q.shape}, expected ({self.n},)", _NONE, _NONE
        return None, measured_q, measured_v

    def _verdict_message(self, verdict: int, joint: int, position: np.ndarray) -> str:
        """The fault message of a :func:`feedback_verdict` other than OK."""
        if verdict == FEEDBACK_NOT_FINITE:
            return "feedback not finite"
        name = self.names[joint] if len(self.names) == self.n else f"joint {joint}"
        measured = float(position[joint])
        if verdict == FEEDBACK_IMPLAUSIBLE:
            lo, hi = self.plausible_lower[joint], self.plausible_upper[joint]
            return (
                f"implausible feedback: {name} measured at {measured:.4f}, outside "
                f"[{lo:.4f}, {hi:.4f}] (the position bounds plus guard.feedback_position_margin)"
            )
        commanded = float(self.q[joint])
        return (
            f"tracking error: {name} measured at {measured:.4f}, {measured - commanded:+.4f} "
            f"from its command {commanded:.4f} (more than guard.max_tracking_error "
            f"{self.max_tracking_error[joint]}: a collision or a blocked joint)"
        )

    def _latch(self, problem: str) -> None:
        self.fault = problem
        self._event(f"fault: {problem}")

    def _event(self, what: str) -> None:
        self.counters.events.append((self.target.now(), what))

    @property
    def at_rest(self) -> bool:
        return bool(np.all(np.abs(self.v) < 1e-9) and np.all(np.abs(self.a) < 1e-6))
