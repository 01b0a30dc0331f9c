"""A kinematic target: the joints follow every command exactly (no dynamics).

For fast tests of the command layer and the guard, and for dry runs. Its clock advances by one
control period per write; :meth:`freeze_feedback` simulates a target whose feedback stops.
"""

from __future__ import annotations

import numpy as np

from anthro_stack.targets.base import Target, TargetError
from anthro_stack.types import JointCommand, JointState


class KinematicTarget(Target):
    """Joint state = last command. ``q0``: start positions of the commanded joints [rad, m];
    ``dt``: period [s]."""

    def __init__(self, q0: np.ndarray, dt: float) -> None:
        self.dt = dt
        self.q = np.array(q0, dtype=float)
        self.v = np.zeros_like(self.q)
        self.t = 0.0
        self.enabled = False
        self.feedback_frozen_at: float | None = None
        self.commands: list[JointCommand] = []

    def enable(self) -> None:
        self.enabled = True

    def disable(self) -> None:
        self.enabled = False

    def read_state(self) -> JointState:
        stamp = self.t if self.feedback_frozen_at is None else self.feedback_frozen_at
        return JointState(self.q.copy(), self.v.copy(), stamp)

    def write(self, command: JointCommand) -> None:
        if not self.enabled:
            raise TargetError("write while disabled")
        self.commands.append(command)
        self.q = command.position.copy()
        self.v = command.velocity.copy()
        self.t += self.dt

    def advance(self, seconds: float) -> None:
        """Let time pass without commands (e.g. a stalled policy process)."""
        self.t += seconds

    def now(self) -> float:
        return self.t

    def freeze_feedback(self) -> None:
        """From now on, feedback timestamps stop advancing (stale feedback)."""
        self.feedback_frozen_at = self.t
