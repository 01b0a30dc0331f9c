"""Online jerk-limited joint trajectories with Ruckig (the only ruckig importer).

:class:`OnlineTrajectory` is sampled once per control tick: ``set_target`` moves the goal (a
new IK solution per policy step), ``step`` advances one tick and returns position, velocity and
acceleration. Ruckig only recomputes when its input changed (new target, or a resync of the
state after the safety guard altered the command); otherwise a step is a sample of the existing
trajectory. Ruckig Community has no position limits: callers keep targets inside the joint
limits (minus a margin) and the guard checks the stream.
"""

from __future__ import annotations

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

#: the results of a good plan (module constants: the per-tick check skips two enum lookups)
_WORKING, _FINISHED = Result.Working, Result.Finished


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
        n = len(max_velocity)
        self.n = n
        self.dt = dt
        self.otg = Ruckig(n, dt)
        self.inp = InputParameter(n)
        self.out = OutputParameter(n)
        self.inp.max_velocity = list(map(float, max_velocity))
        self.inp.max_acceleration = list(map(float, max_acceleration))
        self.inp.max_jerk = list(map(float, max_jerk))
        # previews plan offline on their own instance: the online one keeps its trajectory
        self._preview_otg = Ruckig(n)
        self._preview_inp = InputParameter(n)
        self._preview_inp.max_velocity = self.inp.max_velocity
        self._preview_inp.max_acceleration = self.inp.max_acceleration
        self._preview_inp.max_jerk = self.inp.max_jerk
        self._preview = Trajectory(n)
        self.reset(np.zeros(n))

    def reset(
        self,
        position: np.ndarray,
        velocity: np.ndarray | None = None,
        acceleration: np.ndarray | None = None,
    ) -> None:
        """Set the current state (e.g. after the guard changed the command); target = hold here."""
        zeros = [0.0] * self.n
        self.inp.current_position = list(map(float, position))
        self.inp.current_velocity = zeros if velocity is None else list(map(float, velocity))
        self.inp.current_acceleration = (
            zeros if acceleration is None else list(map(float, acceleration))
        )
        self.inp.control_interface = ControlInterface.Position
        self.inp.target_position = list(map(float, position))
        self.inp.target_velocity = zeros
        self.inp.target_acceleration = zeros
        self._stopping = False
        self._sampling = False

    def set_target(self, position: np.ndarray) -> None:
        """Move to ``position`` and stop there (position interface)."""
        if self._stopping:
            # back from a stop: the position interface with zero target velocity again
            self.inp.control_interface = ControlInterface.Position
            self.inp.target_velocity = [0.0] * self.n
            self._stopping = False
        self.inp.target_position = np.asarray(position, dtype=float).tolist()
        self._sampling = False

    def stop(self) -> None:
        """Jerk-limited stop: the velocity interface with target velocity 0."""
        self._stopping = True
        self.inp.control_interface = ControlInterface.Velocity
        self.inp.target_velocity = [0.0] * self.n
        self.inp.target_acceleration = [0.0] * self.n
        self._sampling = False

    @property
    def position(self) -> np.ndarray:
        """Where the next period starts [rad, m]."""
        return np.array(self.inp.current_position)

    def preview(self, position: np.ndarray, step: float) -> np.ndarray:
        """Positions of the plan from the current state to ``position`` (at rest), sampled every
        ``step`` seconds and at its end, shape (k, n). Plans offline: the online trajectory is
        not touched.

        Raises:
            TrajectoryError: Ruckig refused the input.
        """
        inp = self._preview_inp
        inp.current_position = self.inp.current_position
        inp.current_velocity = self.inp.current_velocity
        inp.current_acceleration = self.inp.current_acceleration
        inp.target_position = np.asarray(position, dtype=float).tolist()
        try:
            result = self._preview_otg.calculate(inp, self._preview)
        except RuckigError as exc:
            raise TrajectoryError(str(exc)) from exc
        if result is not _WORKING and result is not _FINISHED:
            raise TrajectoryError(f"ruckig returned {result}")
        end = self._preview.duration
        times = [*np.arange(step, end, step).tolist(), end]
        at = self._preview.at_time
        return np.array([at(t)[0] for t in times])

    def step_position(self) -> np.ndarray:
        """Advance one control period; returns the new position (the per-tick call)."""
        try:
            result = self.otg.update(self.inp, self.out)
        except RuckigError as exc:
            raise TrajectoryError(str(exc)) from exc
        if result is not _WORKING and result is not _FINISHED:
            raise TrajectoryError(f"ruckig returned {result}")
        out = self.out
        out.pass_to_input(self.inp)
        self._sampling = True
        return np.array(out.new_position)

    def samples(self, count: int) -> np.ndarray | None:
        """The positions the next ``count`` :meth:`step_position` calls return, shape
        (count, n), without advancing: the plan Ruckig last computed, sampled at the times its
        online update reaches them (bit for bit). None while the next step would plan anew
        (after :meth:`reset`, :meth:`set_target` or :meth:`stop`, before a step)."""
        if not self._sampling:
            return None
        at = self.out.trajectory.at_time
        t, dt = self.out.time, self.dt
        rows = []
        for _ in range(count):
            t += dt  # (the accumulation of Ruckig's update: its time, not k * dt)
            rows.append(at(t)[0])
        return np.array(rows)

    def advance(self, count: int) -> None:
        """:meth:`step_position` ``count`` times, discarding the positions (after they were
        taken from :meth:`samples`)."""
        update, inp, out = self.otg.update, self.inp, self.out
        for _ in range(count):
            result = update(inp, out)
            if result is not _WORKING and result is not _FINISHED:
                raise TrajectoryError(f"ruckig returned {result}")
            out.pass_to_input(inp)

    def step(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance one control period; returns (position, velocity, acceleration)."""
        q = self.step_position()
        return q, np.array(self.out.new_velocity), np.array(self.out.new_acceleration)
