"""Pick-and-Place: grasp the cube and hold it at a goal in the air (paper)."""

from __future__ import annotations

import numpy as np

from anthro_stack.envs.tasks.base import Task


class PickAndPlace(Task):
    name = "pick_and_place"
    gripper_blocked = False

    def sample_goal(self, rng: np.random.Generator, object_position: np.ndarray) -> np.ndarray:
        xy = rng.uniform(self.region.object_low, self.region.object_high)
        height = rng.uniform(*self.region.goal_height)
        return np.array([xy[0], xy[1], self.cube_half + height])
