"""Scripted experts with privileged state, acting through the same action interface.

They read positions from the observation (the cube, the goal, the hand) and return actions in
[-1, 1] that the env scales by the current clip limit, like the policy's. The gripper's geometry
in the working orientation is the robot's (its robot file's ``[expert]``,
:class:`~anthro_stack.robot.ExpertSpec`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from anthro_stack.config import DEFAULT_CLIP_LIMIT
from anthro_stack.envs.layout import observation_fields, slices
from anthro_stack.robot import RobotSpec, load_robot


class ScriptedExpert:
    """A state machine per task. ``clip_limit`` [m per step] must match the env's; its actions
    are scaled by it (``action_mode`` "scale"). ``robot``: whose gripper (its ``expert``
    geometry; default ``anthro_arm``). A :class:`anthro_stack.runtime.Policy`."""

    action_mode = "scale"
    command_state = False

    def __init__(
        self, task: str, clip_limit: float = DEFAULT_CLIP_LIMIT, robot: RobotSpec | None = None
    ) -> None:
        #: the robot it acts for (its gripper's geometry, ``robot.expert``)
        self.robot = load_robot() if robot is None else robot
        g = self.robot.expert
        self.block_offset = np.array(g.push_block_offset)
        self.block_half = np.array(g.push_block_half)
        self.grasp_offset = np.array(g.grasp_offset)
        self.hand_z, self.open_enough, self.grasp_lift = g.hand_z, g.open_enough, g.grasp_lift
        self.task = task
        self.clip_limit = clip_limit
        self.sl = slices(observation_fields(task))
        self.phase = "approach"
        self.closed_steps = 0

    def reset(self) -> None:
        self.phase = "approach"
        self.closed_steps = 0

    def _move(self, ee: np.ndarray, target: np.ndarray, max_step: float) -> np.ndarray:
        d = target - ee
        n = float(np.linalg.norm(d))
        if n > max_step:
            d *= max_step / n
        return np.clip(d / self.clip_limit, -1.0, 1.0)

    def act_obs(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        return self.act(obs)

    def act(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        o = obs["observation"]
        ee = o[self.sl["ee_position"]]
        cube = o[self.sl["object_position"]]
        goal = obs["desired_goal"]
        if self.task == "push":
            return self._push(ee, cube, goal)
        return self._pick(ee, cube, goal, float(o[self.sl["hand_opening"]][0]))

    # --- push ---------------------------------------------------------------------------
    def _push(self, ee: np.ndarray, cube: np.ndarray, goal: np.ndarray) -> np.ndarray:
        to_goal = goal[:2] - cube[:2]
        dist = float(np.linalg.norm(to_goal))
        d = to_goal / max(dist, 1e-6)
        half = float(self.block_half @ np.abs(d))
        behind_block = cube[:2] - d * (0.025 + half + 0.012)
        behind_ee = np.r_[behind_block - self.block_offset[:2], self.hand_z]
        block = ee[:2] + self.block_offset[:2]
        # lateral offset of the block from the cube-goal line, and progress along it
        rel = block - cube[:2]
        lateral = abs(rel[0] * d[1] - rel[1] * d[0])
        along = float(rel @ d)
        a = np.zeros(4)
        a[3] = -1.0
        if dist < 0.015:
            return a  # there: hold still
        if self.phase == "push" and (lateral > 0.02 or along > -0.02):
            self.phase = "approach"  # lost the cube: go round again
        if self.phase == "approach":
            above = behind_ee.copy()
            above[2] = 0.10
            if np.linalg.norm(ee[:2] - above[:2]) < 0.015:
                self.phase = "descend"
            else:
                target = above if ee[2] > 0.07 else np.r_[ee[:2], 0.10]
                a[:3] = self._move(ee, target, 0.08)
        if self.phase == "descend":
            if abs(ee[2] - self.hand_z) < 0.01 and np.linalg.norm(ee[:2] - behind_ee[:2]) < 0.02:
                self.phase = "push"
            else:
                a[:3] = self._move(ee, behind_ee, 0.05)
        if self.phase == "push":
            push_to = np.r_[goal[:2] - d * (0.025 + half) - self.block_offset[:2], self.hand_z]
            a[:3] = self._move(ee, push_to, 0.025)
        return a

    # --- pick and place -----------------------------------------------------------------
    def _pick(
        self, ee: np.ndarray, cube: np.ndarray, goal: np.ndarray, opening: float
    ) -> np.ndarray:
        grasp_ee = cube - self.grasp_offset
        grasp_ee[2] = self.hand_z + (cube[2] - 0.025)
        a = np.zeros(4)
        if (
            self.phase in ("carry", "close")
            and np.linalg.norm(cube - (ee + np.r_[0, 0, -self.grasp_lift])) > 0.04
        ):
            self.phase = "approach"  # dropped it
            self.closed_steps = 0
        if self.phase == "approach":
            above = grasp_ee + np.array([0.0, 0.0, 0.08])
            a[3] = 1.0
            if np.linalg.norm(ee[:2] - above[:2]) < 0.01 and opening > self.open_enough:
                self.phase = "descend"
            else:
                target = above if ee[2] > cube[2] + 0.05 else np.r_[ee[:2], cube[2] + 0.09]
                a[:3] = self._move(ee, target, 0.08)
        if self.phase == "descend":
            a[3] = 1.0
            if np.linalg.norm(ee - grasp_ee) < 0.008:
                self.phase = "close"
            else:
                a[:3] = self._move(ee, grasp_ee, 0.03)
        if self.phase == "close":
            a[3] = -1.0
            self.closed_steps += 1
            a[:3] = self._move(ee, grasp_ee, 0.01)
            if self.closed_steps >= 6:
                self.phase = "carry"
        if self.phase == "carry":
            a[3] = -1.0
            # the cube sits between the pads, grasp_offset from ee, once closed on it
            a[:3] = self._move(ee, goal - np.array([0.0, 0.0, 0.0]), 0.04)
        return a
