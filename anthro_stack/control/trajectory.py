"""Online jerk-limited joint trajectories with Ruckig (the only ruckig importer).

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
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
from ruckig import ControlInterface, InputParameter, Result, Ruckig, RuckigError, Trajectory

#: the result of a good calculation (a module constant: the check skips an enum lookup)
_WORKING = Result.Working


def _passes(
    at: Callable[[float], tuple[list[float], list[float], list[float]]],
    times: list[float],
    stride: int,
) -> Iterator[np.ndarray]:
    first = [*range(stride - 1, len(times) - 1, stride), len(times) - 1]
    yield np.array([at(times[i])[0] for i in first])
    taken = set(first)
    rest = [t for i, t in enumerate(times) if i not in taken]
    if rest:
        yield np.array([at(t)[0] for t in rest])


class TrajectoryError(RuntimeError):
    """Ruckig refused an input (one that would have to break a limit)."""


class OnlineTrajectory:
    """Per-joint jerk-limited trajectory generator at a fixed control period.

    Args:
        dt: control period [s].
        max_velocity, max_acceleration, max_jerk: per joint limits (rad/s, rad/s^2, rad/s^3;
            m/... for the hand), shape (n,).
    """

    def __init__(
        self,
        dt: float,
        max_velocity: np.ndarray,
        max_acceleration: np.ndarray,
        max_jerk: np.ndarray,
    ) -> None:
        n = self.n = len(max_velocity)
        self.dt = dt
        limits = [list(map(float, x)) for x in (max_velocity, max_acceleration, max_jerk)]
        # the online plan's calculator and input; target velocity and acceleration stay 0
        # (the position interface stops at the target, a stop comes to rest)
        self._otg, self._inp = Ruckig(n), InputParameter(n)
        # previews plan on their own instance and input
        self._preview_otg, self._preview_inp = Ruckig(n), InputParameter(n)
        for inp in (self._inp, self._preview_inp):
            inp.max_velocity, inp.max_acceleration, inp.max_jerk = limits
        self._plan = Trajectory(n)
        #: the plan's time [s] (Ruckig's ``OutputParameter.time``)
        self._time = 0.0
        #: the input: its current state (position, velocity, acceleration lists), its interface
        #: and target position
        self._state: tuple[list[float], list[float], list[float]] = ([], [], [])
        self._interface = ControlInterface.Position
        self._target: list[float] = []
        #: the input the plan was calculated from (Ruckig's ``current_input``), its current
        #: state passed on by each update; None before the first plan
        self._planned: tuple[object, list[float], tuple[list[float], ...]] | None = None
        #: whether the input may differ from ``_planned`` (set by reset, set_target, stop)
        self._changed = True
        #: previews from the current state by target (their plans, for reuse)
        self._previews: dict[tuple[float, ...], Trajectory] = {}
        self._previews_state = self._state
        self._spare: list[Trajectory] = []
        self.reset(np.zeros(n))

    def reset(
        self,
        position: np.ndarray,
        velocity: np.ndarray | None = None,
        acceleration: np.ndarray | None = None,
    ) -> None:
        """Set the current state (e.g. after the guard changed the command); target = hold here."""
        zeros = [0.0] * self.n
        p = list(map(float, position))
        self._state = (
            p,
            zeros if velocity is None else list(map(float, velocity)),
            zeros if acceleration is None else list(map(float, acceleration)),
        )
        self._interface = ControlInterface.Position
        self._target = p
        self._changed = True

    def set_target(self, position: np.ndarray) -> None:
        """Move to ``position`` and stop there (position interface)."""
        self._interface = ControlInterface.Position
        self._target = np.asarray(position, dtype=float).tolist()
        self._changed = True

    def stop(self) -> None:
        """Jerk-limited stop: the velocity interface with target velocity 0."""
        self._interface = ControlInterface.Velocity
        self._changed = True

    @property
    def position(self) -> np.ndarray:
        """Where the next period starts [rad, m]."""
        return np.array(self._state[0])

    def preview(self, position: np.ndarray, step: float) -> np.ndarray:
        """Positions of the plan from the current state to ``position`` (at rest), sampled every
        ``step`` seconds and at its end, shape (k, n). Plans offline: the online trajectory is
        not touched. The plan is kept while the state stays: if the target is set to the same
        ``position``, it becomes the online plan.

        Raises:
            TrajectoryError: Ruckig refused the input.
        """
        plan, times = self._plan_preview(position, step)
        at = plan.at_time
        return np.array([at(t)[0] for t in times])

    def preview_passes(
        self, position: np.ndarray, step: float, stride: int
    ) -> Iterator[np.ndarray]:
        """:meth:`preview`'s positions in two passes, sampled as they are asked for: every
        ``stride``-th time and the end first, then the others. A check of every sample can stop
        after the first pass that fails and sample no further.

        Raises:
            TrajectoryError: Ruckig refused the input (at the call, not in the iteration).
        """
        plan, times = self._plan_preview(position, step)
        return _passes(plan.at_time, times, stride)

    def _plan_preview(self, position: np.ndarray, step: float) -> tuple[Trajectory, list[float]]:
        if self._previews_state is not self._state:
            self._spare.extend(self._previews.values())
            self._previews.clear()
            self._previews_state = self._state
        inp = self._preview_inp
        inp.current_position, inp.current_velocity, inp.current_acceleration = self._state
        target = np.asarray(position, dtype=float).tolist()
        inp.target_position = target
        plan = self._spare.pop() if self._spare else Trajectory(self.n)
        try:
            result = self._preview_otg.calculate(inp, plan)
        except RuckigError as exc:
            self._spare.append(plan)
            raise TrajectoryError(str(exc)) from exc
        if result is not _WORKING:
            self._spare.append(plan)
            raise TrajectoryError(f"ruckig returned {result}")
        key = tuple(target)
        if key in self._previews:
            self._spare.append(self._previews[key])
        self._previews[key] = plan
        end = plan.duration
        return plan, [*np.arange(step, end, step).tolist(), end]

    def _ensure_plan(self) -> None:
        """The first half of Ruckig's online update: plan anew if the input differs from the
        one the plan was computed from (a preview of this very input is taken as it is)."""
        if not self._changed:
            return
        planned = self._planned
        if (
            planned is not None
            and planned[0] == self._interface
            and planned[1] == self._target
            and planned[2] == self._state
        ):
            self._changed = False
            return
        reuse = None
        if self._interface == ControlInterface.Position and self._previews_state is self._state:
            reuse = self._previews.pop(tuple(self._target), None)
        if reuse is not None:
            self._spare.append(self._plan)
            self._plan = reuse
        else:
            inp = self._inp
            inp.control_interface = self._interface
            inp.current_position, inp.current_velocity, inp.current_acceleration = self._state
            inp.target_position = self._target
            try:
                result = self._otg.calculate(inp, self._plan)
            except RuckigError as exc:
                raise TrajectoryError(str(exc)) from exc
            if result is not _WORKING:
                raise TrajectoryError(f"ruckig returned {result}")
        self._planned = (self._interface, self._target, self._state)
        self._time = 0.0
        self._changed = False

    def _advance_to(self, time: float) -> None:
        # the second half: the state at the plan's new time becomes the input's and the
        # planned input's current state (Ruckig's pass_to_input on both)
        self._time = time
        p, v, a = self._plan.at_time(time)
        state = self._state = (p, v, a)
        planned = self._planned
        assert planned is not None
        self._planned = (planned[0], planned[1], state)

    def step_position(self) -> np.ndarray:
        """Advance one control period; returns the new position (the per-tick call)."""
        self._ensure_plan()
        self._advance_to(self._time + self.dt)
        return np.array(self._state[0])

    def samples(self, count: int) -> np.ndarray | None:
        """The positions the next ``count`` :meth:`step_position` calls return, shape
        (count, n), without advancing (planning first if the input changed). None if Ruckig
        refuses the input (the next :meth:`step_position` raises)."""
        try:
            self._ensure_plan()
        except TrajectoryError:
            return None
        at = self._plan.at_time
        t, dt = self._time, self.dt
        rows = []
        for _ in range(count):
            t += dt  # (the accumulation of Ruckig's update: its time, not k * dt)
            rows.append(at(t)[0])
        return np.array(rows)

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
        return q, np.array(self._state[1]), np.array(self._state[2])
