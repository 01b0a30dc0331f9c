"""Online jerk-limited joint trajectories with Ruckig (the package's only ruckig importer).

:class:`OnlineTrajectory` is sampled once per control tick by Ruckig's own online update
(``Ruckig.update``): ``set_target`` moves the goal (a new IK solution per policy step), ``stop``
asks for a jerk-limited stop, ``step`` advances one tick and returns position, velocity and
acceleration. Ruckig plans anew only when its input changed. :meth:`OnlineTrajectory.preview`
plans offline from the same current state (``Ruckig.calculate``), so the clearance step checks
the very motion the online update then runs. Ruckig Community has no position limits: callers
keep targets inside the joint limits (minus a margin) and the guard checks the stream.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
from ruckig import (
    ControlInterface,
    InputParameter,
    OutputParameter,
    Result,
    Ruckig,
    RuckigError,
    Trajectory,
)

#: the results of an update that produced a new state
_GOOD = (Result.Working, Result.Finished)


class TrajectoryError(RuntimeError):
    """Ruckig refused an input (one that would have to break a limit, or is not finite)."""


def check_times(end: float, step: float, stride: int) -> tuple[np.ndarray, int]:
    """The times [s] a plan of duration ``end`` is checked at, and how many of them the first
    pass holds: ``step, 2 step, ...`` below ``end``, and ``end``; every ``stride``-th and the
    end first, then the others in order (``stride`` 1: all in order, one pass)."""
    count = max(math.ceil((end - step) / step), 0) + 1
    first = [i for i in range(stride - 1, count - 1, stride)] + [count - 1]
    rest = [i for i in range(count - 1) if (i + 1) % stride]
    times = [step * (i + 1) for i in first[:-1]] + [end] + [step * (i + 1) for i in rest]
    return np.array(times), len(first)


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
        self._online, self._offline = Ruckig(n, dt), Ruckig(n)
        self._inp, self._preview_inp = InputParameter(n), InputParameter(n)
        for inp in (self._inp, self._preview_inp):
            inp.max_velocity = np.asarray(max_velocity, dtype=np.float64).tolist()
            inp.max_acceleration = np.asarray(max_acceleration, dtype=np.float64).tolist()
            inp.max_jerk = np.asarray(max_jerk, dtype=np.float64).tolist()
        self._out = OutputParameter(n)
        self._plan = Trajectory(n)
        self.reset(np.zeros(n))

    def reset(
        self,
        position: np.ndarray,
        velocity: np.ndarray | None = None,
        acceleration: np.ndarray | None = None,
    ) -> None:
        """Set the current state (e.g. after the guard changed the command); target = hold here."""
        inp, zero = self._inp, [0.0] * self.n
        inp.current_position = np.asarray(position, dtype=np.float64).tolist()
        inp.current_velocity = zero if velocity is None else np.asarray(velocity).tolist()
        inp.current_acceleration = (
            zero if acceleration is None else np.asarray(acceleration).tolist()
        )
        self.set_target(position)

    def set_target(self, position: np.ndarray) -> None:
        """Move to ``position`` and stop there (position interface)."""
        self._inp.control_interface = ControlInterface.Position
        self._inp.target_position = np.asarray(position, dtype=np.float64).tolist()

    def stop(self) -> None:
        """Jerk-limited stop: the velocity interface with target velocity 0."""
        self._inp.control_interface = ControlInterface.Velocity

    @property
    def position(self) -> np.ndarray:
        """Where the next period starts [rad, m]."""
        return np.array(self._inp.current_position)

    def _plan_to(self, position: np.ndarray) -> float:
        """Plan from the current state to ``position`` (at rest) into the preview plan;
        returns its duration [s]."""
        src, inp = self._inp, self._preview_inp
        inp.current_position = src.current_position
        inp.current_velocity = src.current_velocity
        inp.current_acceleration = src.current_acceleration
        inp.target_position = np.asarray(position, dtype=np.float64).tolist()
        try:
            result = self._offline.calculate(inp, self._plan)
        except RuckigError as exc:
            raise TrajectoryError(str(exc)) from None
        if result != Result.Working:
            raise TrajectoryError(f"ruckig returned {result}")
        return float(self._plan.duration)

    def _positions(self, times: np.ndarray) -> np.ndarray:
        at = self._plan.at_time
        return np.array([at(t)[0] for t in times.tolist()]).reshape(len(times), self.n)

    def preview(self, position: np.ndarray, step: float) -> np.ndarray:
        """Positions of the plan from the current state to ``position`` (at rest), sampled every
        ``step`` seconds and at its end, shape (k, n). The online trajectory is not touched.

        Raises:
            TrajectoryError: Ruckig refused the input.
        """
        return self._positions(check_times(self._plan_to(position), step, 1)[0])

    def preview_passes(
        self, position: np.ndarray, step: float, stride: int
    ) -> Iterator[np.ndarray]:
        """:meth:`preview`'s positions in two passes, sampled as they are asked for: every
        ``stride``-th time and the end first, then the others. A check of every sample can stop
        after the first pass that fails and sample no further.

        Raises:
            TrajectoryError: Ruckig refused the input (at the call, not in the iteration).
        """
        times, first = check_times(self._plan_to(position), step, stride)
        return self._passes(times, first)

    def _passes(self, times: np.ndarray, first: int) -> Iterator[np.ndarray]:
        yield self._positions(times[:first])
        if first < times.size:
            yield self._positions(times[first:])

    def step_position(self) -> np.ndarray:
        """Advance one control period; returns the new position (the per-tick call).

        Raises:
            TrajectoryError: Ruckig refused the input (the state is left as it was).
        """
        try:
            result = self._online.update(self._inp, self._out)
        except RuckigError as exc:
            raise TrajectoryError(str(exc)) from None
        if result not in _GOOD:
            raise TrajectoryError(f"ruckig returned {result}")
        self._out.pass_to_input(self._inp)
        return np.array(self._out.new_position)

    def step(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance one control period; returns (position, velocity, acceleration)."""
        q = self.step_position()
        return q, np.array(self._out.new_velocity), np.array(self._out.new_acceleration)
