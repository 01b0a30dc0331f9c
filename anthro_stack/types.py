"""Small shared value types (frozen, SI units): joint states, commands, statuses."""

from __future__ import annotations

import enum
from typing import NamedTuple

import numpy as np


class JointState(NamedTuple):
    """Feedback of the robot's commanded joints (the arm's, then the gripper's) from a target
    (immutable; a NamedTuple because one is built every control tick, at a fifth of a frozen
    dataclass's cost).

    Attributes:
        position: rad (arm), m (gripper), shape (n,).
        velocity: rad/s, m/s, shape (n,).
        timestamp: when the state was measured, on the target's clock [s].
    """

    position: np.ndarray
    velocity: np.ndarray
    timestamp: float


class JointCommand(NamedTuple):
    """One command for the commanded joints, as written by the safety guard (immutable, like
    :class:`JointState`).

    ``velocity`` and ``acceleration`` are the finite differences of the written position stream
    (feed-forward for targets that use them).

    Attributes:
        position: rad, m, shape (n,).
        velocity: rad/s, m/s, shape (n,).
        acceleration: rad/s^2, m/s^2, shape (n,).
        timestamp: the target's clock when written [s].
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    timestamp: float


class Status(enum.IntEnum):
    """What the command layer did this tick, by severity (the highest condition wins)."""

    OK = 0
    #: The action was clipped, the hand target clamped to the workspace, or the guard limited
    #: the commanded motion.
    CLAMPED = 1
    #: IK could not reach the hand target; the nearest reachable joint target is used.
    UNREACHABLE = 2
    #: The trajectory planner (Ruckig) failed on this tick: the guard's own jerk-limited stop
    #: wrote the command instead, and the next action plans again from what the guard wrote.
    PLANNER_STOP = 3
    #: No new policy action within the command timeout (or a refused non-finite action):
    #: jerk-limited stop, then hold.
    HOLD_STALE_COMMAND = 4
    #: Feedback from the target stale, missing, implausible or faulty: stop; latched until
    #: reset.
    FAULT_FEEDBACK = 5
    #: Emergency stop: stop within limits; latched until reset.
    ESTOP = 6
