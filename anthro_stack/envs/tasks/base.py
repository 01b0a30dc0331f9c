"""What every task shares: the sparse reward and the success test on achieved/desired goals."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from anthro_stack.config import ConfigError, TaskRegionConfig, check_ranges, ranged


@dataclass(frozen=True)
class TaskConfig:
    """Settings of a goal task.

    Attributes:
        distance_threshold: success tolerance delta between cube and goal [m] (paper: 0.05).
        min_goal_distance: a new goal is at least this far from the cube at reset [m], so it
            is never satisfied at the start.
    """

    distance_threshold: float = ranged(0.05, 0.0, 0.5, lo_open=True)
    min_goal_distance: float = ranged(0.08, 0.0, 1.0, lo_open=True)

    def __post_init__(self) -> None:
        check_ranges(self, "TaskConfig")
        if not self.min_goal_distance > self.distance_threshold:
            raise ConfigError(
                f"TaskConfig.min_goal_distance={self.min_goal_distance} must exceed "
                f"distance_threshold={self.distance_threshold}"
            )


def goal_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distance over the last axis [m]. One pair of float64 3-vectors (an env step's)
    takes Python's floats, a quarter of numpy's time for the same number: numpy sums three
    squares left to right (``tests/envs/test_envs.py``)."""
    if (
        type(a) is np.ndarray
        and type(b) is np.ndarray
        and a.shape == b.shape == (3,)
        and a.dtype == b.dtype == np.float64
    ):
        d0, d1, d2 = (a - b).tolist()
        return np.float64(math.sqrt(d0 * d0 + d1 * d1 + d2 * d2))  # type: ignore[return-value]
    return np.linalg.norm(np.asarray(a) - np.asarray(b), axis=-1)


class Task:
    """Base task: subclasses sample the object and the goal."""

    name = "task"
    #: True if the hand stays closed (the policy's dgrip is ignored)
    gripper_blocked = False

    def __init__(
        self, region: TaskRegionConfig, config: TaskConfig = TaskConfig(), cube_half: float = 0.025
    ) -> None:
        self.region = region
        self.config = config
        self.cube_half = cube_half
        self.goal = np.zeros(3)

    def sample_object(self, rng: np.random.Generator) -> np.ndarray:
        xy = rng.uniform(self.region.object_low, self.region.object_high)
        return np.array([xy[0], xy[1], self.cube_half])

    def sample_goal(self, rng: np.random.Generator, object_position: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def reset(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Object start and goal; the goal is never within ``min_goal_distance`` of it."""
        obj = self.sample_object(rng)
        while True:
            goal = self.sample_goal(rng, obj)
            if goal_distance(goal, obj) >= self.config.min_goal_distance:
                break
        self.goal = goal
        return obj, goal

    def is_success(self, achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        return goal_distance(achieved_goal, desired_goal) < self.config.distance_threshold

    def compute_reward(
        self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any = None
    ) -> np.ndarray:
        """Sparse reward (paper eq. 10): 0 if within delta of the goal, else -1.

        Works on single goals (shape (3,)) and batches (shape (..., 3)) alike; pure.
        """
        return self.reward_of(self.is_success(achieved_goal, desired_goal))

    @staticmethod
    def reward_of(success: np.ndarray) -> np.ndarray:
        """The sparse reward of :meth:`is_success`'s answer (what :meth:`compute_reward`
        returns; a step that has the answer already needs no second distance): -1 where not,
        -0.0 where it is (float32)."""
        if type(success) is np.bool_:  # one step's answer: the same number without arrays
            return -np.float32(not success)
        return -(~np.asarray(success)).astype(np.float32)
