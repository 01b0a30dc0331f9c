"""A :class:`~anthro_stack.view.recording.ViewStep` from what a run already holds after a
policy step: the command layer's written command and joint target, the arm's joints, the world
(cube, goal, success, reward) and the step's status. It only reads (nothing it reads changes
the run); the sim and the CAN runs of :mod:`anthro_stack.deploy` both build their steps here,
at the policy step's boundary, outside the ticks."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple, Protocol

import numpy as np

from anthro_stack.types import JointCommand, Status
from anthro_stack.view.recording import ViewStep


class StepSink(Protocol):
    """Where a run sends its view steps (:class:`~anthro_stack.view.live.LiveView`,
    :class:`~anthro_stack.view.recording.Recorder`)."""

    def publish(self, step: ViewStep) -> None: ...


class Where(NamedTuple):
    """Which step: the episode's index in the run, its reset seed, the 0-based policy step."""

    episode: int
    seed: int
    step: int


class World(NamedTuple):
    """The task's side of a step: the cube (position, quaternion xyzw) [m], the goal [m],
    whether the task is solved, the action's hand target [m] (NaN for a refused action) and
    the step's reward (the task's, as the run counts it)."""

    cube: np.ndarray
    goal: np.ndarray
    success: bool
    hand_target: np.ndarray
    reward: float


def tick_rows(commands: Sequence[JointCommand]) -> np.ndarray:
    """(k, J) positions of the commands the guard wrote in a step (J joints; none: (0, 0))."""
    if not commands:
        return np.zeros((0, 0))
    return np.array([c.position for c in commands], dtype=np.float64)


def view_step(
    layer: Any, measured: np.ndarray, where: Where, world: World, status: Status,
    ticks: np.ndarray,
) -> ViewStep:  # fmt: skip
    """The step after a policy period of ``layer``
    (:class:`~anthro_stack.command.CommandLayer`), whose target measured ``measured``."""
    return ViewStep(
        episode=where.episode,
        seed=where.seed,
        step=where.step,
        measured=np.array(measured, dtype=np.float64),
        commanded=np.array(layer.written.position, dtype=np.float64),
        joint_target=np.array(layer.joint_target, dtype=np.float64),
        hand_target=np.array(world.hand_target, dtype=np.float64),
        cube=np.array(world.cube, dtype=np.float64),
        goal=np.array(world.goal, dtype=np.float64),
        status=Status(status),
        clip_limit=float(layer.clip_limit),
        success=bool(world.success),
        reward=float(world.reward),
        fault=layer.guard.fault or "",
        ticks=ticks,
    )


def publish(sinks: Sequence[StepSink], step: ViewStep) -> None:
    for sink in sinks:
        sink.publish(step)
