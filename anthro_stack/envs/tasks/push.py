"""Push: the hand is blocked (pads closed) and pushes the cube to a goal on the table."""

from __future__ import annotations

import numpy as np

from anthro_stack.envs.tasks.base import Task


class Push(Task):
    name = "push"
    #: The pads stay closed; the policy's dgrip is ignored (paper: the end effector is blocked).
    gripper_blocked = True

    def sample_goal(self, rng: np.random.Generator, object_position: np.ndarray) -> np.ndarray:
        xy = rng.uniform(self.region.object_low, self.region.object_high)
        return np.array([xy[0], xy[1], self.cube_half])
