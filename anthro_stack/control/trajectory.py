"""Online jerk-limited joint trajectories with Ruckig (with :mod:`ruckig_c`, the only ruckig
importers).

:class:`OnlineTrajectory` is sampled once per control tick: ``set_target`` moves the goal (a
new IK solution per policy step), ``step`` advances one tick and returns position, velocity and
acceleration. Ruckig only recomputes when its input changed (new target, or a resync of the
state after the safety guard altered the command); otherwise a step is a sample of the existing
trajectory. Ruckig Community has no position limits: callers keep targets inside the joint
limits (minus a margin) and the guard checks the stream.

The online update is Ruckig's own (``Ruckig.update``, ruckig.hpp), written out in Python over
its offline ``calculate`` and ``Trajectory.at_time``: plan anew when the input differs from the
one the plan was computed from (its current state passed on by each update), add the control
period to the plan's time, sample. Written out, a plan the clearance step already computed for
the same state and target (:meth:`OnlineTrajectory.preview`) becomes the online plan without a
second calculation (Ruckig's calculation is deterministic), and :meth:`OnlineTrajectory.samples`
can hand out the first tick of a new plan too. The positions, velocities and accelerations are
those of ``Ruckig.update`` bit for bit (tested against it).

Plans are made and sampled by the compiled Ruckig (:mod:`anthro_stack.control.ruckig_c`, the
same plans bit for bit) where this machine can build it, else by Ruckig's Python binding
(``compiled=False`` asks for the binding). With the compiled one, the stream's samples come
from one compiled call, and compiled checks of previews plan into the trajectory's own plans
(:meth:`OnlineTrajectory.scratch_plans`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
from numba import njit
from ruckig import ControlInterface, InputParameter, Result, Ruckig, RuckigError, Trajectory

from anthro_stack.control import ruckig_c
from anthro_stack.control.ruckig_c import POSITION, VELOCITY

#: the result of a good calculation (a module constant: the check skips an enum lookup)
_WORKING = Result.Working


@njit(cache=True)
def check_times(end: float, step: float, stride: int) -> tuple[np.ndarray, int]:
    """The times [s] a plan of duration ``end`` is checked at, and how many of them the first
    pass holds: those of ``numpy.arange(step, end, step)`` and ``end`` (ceil((end - step) /
    step) times ``step + i * step``: arange's second element is ``step + step``, the rest
    ``step + i * ((step + step) - step)``, the same numbers), every ``stride``-th and the end
    first, then the others in order (``stride`` 1: all in order, one pass)."""
    count = max(math.ceil((end - step) / step), 0) + 1
    times = np.empty(count)
    k, first_pass = 0, 0
    for second in range(2):
        for i in range(count):
            first = i == count - 1 or (i + 1) % stride == 0
            if first != (second == 0):
                continue
            times[k] = end if i == count - 1 else step + i * step
            k += 1
        if second == 0:
            first_pass = k
    return times, first_pass


class TrajectoryError(RuntimeError):
    """Ruckig refused an input (one that would have to break a limit)."""


class _Binding:
    """Plans by Ruckig's Python binding (``ruckig.Trajectory`` objects)."""

    compiled = False

    def __init__(self, limits: list[np.ndarray]) -> None:
        self.n = n = limits[0].size
        self._otg, self._inp = Ruckig(n), InputParameter(n)
        inp = self._inp
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = (x.tolist() for x in limits)

    def new_plan(self) -> Any:
        return Trajectory(self.n)

    def calculate(self, plan: Any, interface: int, state: np.ndarray, target: np.ndarray) -> str:
        """Plan into ``plan``; "" or why Ruckig refused."""
        inp = self._inp
        inp.control_interface = (
            ControlInterface.Velocity if interface == VELOCITY else ControlInterface.Position
        )
        inp.current_position, inp.current_velocity, inp.current_acceleration = state.tolist()
        inp.target_position = target.tolist()
        try:
            result = self._otg.calculate(inp, plan)
        except RuckigError as exc:
            return str(exc)
        return "" if result is _WORKING else f"ruckig returned {result}"

    def duration(self, plan: Any) -> float:
        return float(plan.duration)

    def state_at(self, plan: Any, time: float) -> np.ndarray:
        return np.array(plan.at_time(time))

    def positions(self, plan: Any, times: np.ndarray) -> np.ndarray:
        at = plan.at_time
        return np.array([at(t)[0] for t in times.tolist()])

    def positions_every(self, plan: Any, time: float, period: float, count: int) -> np.ndarray:
        at, rows = plan.at_time, []
        for _ in range(count):
            time += period  # (the accumulation of Ruckig's update: its time, not k * period)
            rows.append(at(time)[0])
        return np.array(rows)


class _Compiled:
    """Plans by the compiled Ruckig (plan handles of a :class:`ruckig_c.Planner`)."""

    compiled = True

    def __init__(self, limits: list[np.ndarray]) -> None:
        self.n = limits[0].size
        self.planner = ruckig_c.Planner(*limits)
        self.handle = self.planner.handle
        if not all(f.overloads for f in _COMPILED):  # (.signatures: ~5 us each)
            # compile (or load) them now, not on a control loop's first tick
            plan, state = self.new_plan(), np.zeros((3, self.n))
            self.calculate(plan, POSITION, state, state[0])
            self.duration(plan)
            self.state_at(plan, 0.0)
            self.positions(plan, np.zeros(1))
            self.positions_every(plan, 0.0, 1e-3, 1)

    def new_plan(self) -> Any:
        return self.planner.new_plan()

    def calculate(self, plan: Any, interface: int, state: np.ndarray, target: np.ndarray) -> str:
        code = ruckig_c.calculate(self.handle, plan, interface, state, target)
        return "" if code == 0 else _why(code)

    def duration(self, plan: Any) -> float:
        return float(ruckig_c.duration(plan))

    def state_at(self, plan: Any, time: float) -> np.ndarray:
        out = np.empty((3, self.n))
        ruckig_c.state_at(self.handle, plan, time, out)
        return out

    def positions(self, plan: Any, times: np.ndarray) -> np.ndarray:
        out = np.empty((times.size, self.n))
        ruckig_c.positions_at(self.handle, plan, times, out)
        return out

    def positions_every(self, plan: Any, time: float, period: float, count: int) -> np.ndarray:
        out = np.empty((count, self.n))
        ruckig_c.positions_every(self.handle, plan, time, period, out)
        return out


#: the compiled Ruckig's functions :class:`_Compiled` calls
_COMPILED = (
    ruckig_c.calculate,
    ruckig_c.duration,
    ruckig_c.state_at,
    ruckig_c.positions_at,
    ruckig_c.positions_every,
)


def _why(code: int) -> str:
    """The message of the compiled Ruckig's result ``code`` (a refusal), as the binding's."""
    if code in (ruckig_c.RUCKIG_ERROR, ruckig_c.OTHER_ERROR):
        return ruckig_c.last_error()
    return f"ruckig returned {Result(code)}"


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    # Ruckig's comparison of inputs: element by element (so -0.0 equals 0.0)
    return a is b or a.tolist() == b.tolist()


class OnlineTrajectory:
    """Per-joint jerk-limited trajectory generator at a fixed control period.

    Args:
        dt: control period [s].
        max_velocity, max_acceleration, max_jerk: per joint limits (rad/s, rad/s^2, rad/s^3;
            m/... for the hand), shape (n,).
        compiled: plan with the compiled Ruckig (True: required; None: where it builds,
            :func:`ruckig_c.unavailable` says why not) or the binding (False).
    """

    def __init__(
        self,
        dt: float,
        max_velocity: np.ndarray,
        max_acceleration: np.ndarray,
        max_jerk: np.ndarray,
        compiled: bool | None = None,
    ) -> None:
        n = self.n = len(max_velocity)
        self.dt = dt
        limits = [np.array(x, dtype=np.float64) for x in (max_velocity, max_acceleration, max_jerk)]
        if compiled is None:
            compiled = ruckig_c.load() is not None
        # (target velocity and acceleration stay 0: the position interface stops at the
        # target, a stop comes to rest)
        self._backend: _Binding | _Compiled = _Compiled(limits) if compiled else _Binding(limits)
        #: whether plans are the compiled Ruckig's
        self.compiled = compiled
        self._plan = self._backend.new_plan()
        #: the plan's time [s] (Ruckig's ``OutputParameter.time``)
        self._time = 0.0
        #: the input: its current state (3 x n: position, velocity, acceleration), its
        #: interface and target position
        self._state = np.zeros((3, n))
        self._interface = POSITION
        self._target = np.zeros(n)
        #: the input the plan was calculated from (Ruckig's ``current_input``), its current
        #: state passed on by each update; None before the first plan
        self._planned: tuple[int, np.ndarray, np.ndarray] | None = None
        #: whether the input may differ from ``_planned`` (set by reset, set_target, stop)
        self._changed = True
        #: previews from the current state by target (their plans, for reuse)
        self._previews: dict[tuple[float, ...], Any] = {}
        self._previews_state = self._state
        self._spare: list[Any] = []
        #: the plans of compiled checks (:meth:`scratch_plans`) and the planner's handle
        self._check_plans: np.ndarray | None = None
        self._scratch_state = self._state
        self._handle = np.uint64(0)
        if isinstance(self._backend, _Compiled):
            self._handle = self._backend.handle
            self._check_plans = np.array([self._backend.new_plan() for _ in range(2)])
        self.reset(np.zeros(n))

    def reset(
        self,
        position: np.ndarray,
        velocity: np.ndarray | None = None,
        acceleration: np.ndarray | None = None,
    ) -> None:
        """Set the current state (e.g. after the guard changed the command); target = hold here."""
        state = np.zeros((3, self.n))
        state[0] = position
        if velocity is not None:
            state[1] = velocity
        if acceleration is not None:
            state[2] = acceleration
        self._state = state
        self._interface = POSITION
        self._target = state[0].copy()
        self._changed = True

    def set_target(self, position: np.ndarray) -> None:
        """Move to ``position`` and stop there (position interface)."""
        self._interface = POSITION
        self._target = np.array(position, dtype=np.float64)
        self._changed = True

    def stop(self) -> None:
        """Jerk-limited stop: the velocity interface with target velocity 0."""
        self._interface = VELOCITY
        self._changed = True

    @property
    def position(self) -> np.ndarray:
        """Where the next period starts [rad, m]."""
        return self._state[0].copy()

    def preview(self, position: np.ndarray, step: float) -> np.ndarray:
        """Positions of the plan from the current state to ``position`` (at rest), sampled every
        ``step`` seconds and at its end, shape (k, n). Plans offline: the online trajectory is
        not touched. The plan is kept while the state stays: if the target is set to the same
        ``position``, it becomes the online plan.

        Raises:
            TrajectoryError: Ruckig refused the input.
        """
        plan, end = self._plan_preview(position, step)
        return self._backend.positions(plan, check_times(end, step, 1)[0])

    def preview_passes(
        self, position: np.ndarray, step: float, stride: int
    ) -> Iterator[np.ndarray]:
        """:meth:`preview`'s positions in two passes, sampled as they are asked for: every
        ``stride``-th time and the end first, then the others. A check of every sample can stop
        after the first pass that fails and sample no further.

        Raises:
            TrajectoryError: Ruckig refused the input (at the call, not in the iteration).
        """
        plan, end = self._plan_preview(position, step)
        return self._passes(plan, *check_times(end, step, stride))

    def _passes(self, plan: Any, times: np.ndarray, first: int) -> Iterator[np.ndarray]:
        yield self._backend.positions(plan, times[:first])
        if first < times.size:
            yield self._backend.positions(plan, times[first:])

    def _current_previews(self) -> dict[tuple[float, ...], Any]:
        # previews are plans from the current state: a new state retires them
        if self._previews_state is not self._state:
            self._spare.extend(self._previews.values())
            self._previews.clear()
            self._previews_state = self._state
        return self._previews

    def _plan_preview(self, position: np.ndarray, step: float) -> tuple[Any, float]:
        previews = self._current_previews()
        target = np.array(position, dtype=np.float64)
        plan = self._spare.pop() if self._spare else self._backend.new_plan()
        why = self._backend.calculate(plan, POSITION, self._state, target)
        if why:
            self._spare.append(plan)
            raise TrajectoryError(why)
        self._keep_preview(previews, target, plan)
        return plan, self._backend.duration(plan)

    def _keep_preview(
        self, previews: dict[tuple[float, ...], Any], target: np.ndarray, plan: Any
    ) -> None:
        key = tuple(target.tolist())
        if key in previews:
            self._spare.append(previews[key])
        previews[key] = plan

    def scratch_plans(self) -> tuple[np.uint64, np.ndarray, np.ndarray]:
        """For a compiled check of previews (compiled Ruckig only): the planner's handle, the
        current state (3 x n, read-only use) and two plans (uint64 handles, this trajectory's
        own) to plan into from that state. A plan to keep goes back with :meth:`keep_scratch`."""
        if self._check_plans is None:
            raise RuntimeError("scratch_plans needs the compiled Ruckig (compiled=True)")
        self._scratch_state = self._state
        return self._handle, self._state, self._check_plans

    def keep_scratch(self, index: int, target: np.ndarray) -> None:
        """Keep :meth:`scratch_plans`' plan ``index``, the plan to ``target`` from the state
        they were handed out with, as that target's preview (a spare plan takes its place)."""
        plans = self._check_plans
        assert plans is not None
        if self._scratch_state is not self._state:
            return  # (planned from a state that has passed: no preview of the current one)
        previews = self._current_previews()
        plan = plans[index]
        plans[index] = self._spare.pop() if self._spare else self._backend.new_plan()
        self._keep_preview(previews, target, plan)

    def _ensure_plan(self) -> None:
        """The first half of Ruckig's online update: plan anew if the input differs from the
        one the plan was computed from (a preview of this very input is taken as it is)."""
        if not self._changed:
            return
        planned = self._planned
        if (
            planned is not None
            and planned[0] == self._interface
            and _same(planned[1], self._target)
            and _same(planned[2], self._state)
        ):
            self._changed = False
            return
        reuse = None
        if self._interface == POSITION and self._previews_state is self._state:
            reuse = self._previews.pop(tuple(self._target.tolist()), None)
        if reuse is not None:
            self._spare.append(self._plan)
            self._plan = reuse
        else:
            why = self._backend.calculate(self._plan, self._interface, self._state, self._target)
            if why:
                raise TrajectoryError(why)
        self._planned = (self._interface, self._target, self._state)
        self._time = 0.0
        self._changed = False

    def _advance_to(self, time: float) -> None:
        # the second half: the state at the plan's new time becomes the input's and the
        # planned input's current state (Ruckig's pass_to_input on both)
        self._time = time
        state = self._state = self._backend.state_at(self._plan, time)
        planned = self._planned
        assert planned is not None
        self._planned = (planned[0], planned[1], state)

    def step_position(self) -> np.ndarray:
        """Advance one control period; returns the new position (the per-tick call)."""
        self._ensure_plan()
        self._advance_to(self._time + self.dt)
        return self._state[0].copy()

    def samples(self, count: int) -> np.ndarray | None:
        """The positions the next ``count`` :meth:`step_position` calls return, shape
        (count, n), without advancing (planning first if the input changed). None if Ruckig
        refuses the input (the next :meth:`step_position` raises)."""
        try:
            self._ensure_plan()
        except TrajectoryError:
            return None
        return self._backend.positions_every(self._plan, self._time, self.dt, count)

    def advance(self, count: int) -> None:
        """:meth:`step_position` ``count`` times, discarding the positions (after they were
        taken from :meth:`samples`)."""
        self._ensure_plan()
        t, dt = self._time, self.dt
        for _ in range(count):
            t += dt
        self._advance_to(t)

    def step(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance one control period; returns (position, velocity, acceleration)."""
        q = self.step_position()
        return q, self._state[1].copy(), self._state[2].copy()
