"""Goal-conditioned Gymnasium env = Robot (the arm behind the command layer) + Task.

Actions ``[dx, dy, dz, dgrip]`` in [-1, 1] go to :class:`anthro_stack.command.CommandLayer`,
the same path the sim deployment and the CAN target use, which makes them metres per policy
step: scaled by the current action-clip limit (``action_mode="scale"``, the default) or taken
as metres and clipped to it (``"clip"``, the paper's eq. 8; reset option ``action_mode``).
One step = 20 control ticks of 1/240 s (12 Hz, paper).

Episodes: the env never terminates; it is truncated after 150 steps (``max_episode_steps`` at
registration), as in the paper, so every stored episode has the same length and HER needs no
special case. ``info["is_success"]`` is reported at every step.

Determinism: each reset starts the PyBullet world afresh (:meth:`Scene.rebuild`: in place where
the episode changed only the motion, else from the URDF; PyBullet's state snapshots do not
restore contact caches), so ``reset(seed=s)`` plus the same actions reproduce the observations
bit for bit, whatever ran before.

Randomization (``randomization=`` a profile name, file or :class:`Profile`): every reset draws
the episode's :class:`~anthro_stack.randomization.Perturbation` from its own generator, seeded by
the reset seed (the cube and goal of a seed stay the nominal ones). It acts on the scene that is
built, the target (late commands, jitter, motor model, friction, noisy quantized joint states)
and the cube estimate in the observation (a camera); reward, success and ``achieved_goal`` stay
on the true cube. ``info["perturbation"]`` at reset lists what differs from nominal.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from anthro_stack.command import CommandLayer, start_pose
from anthro_stack.config import (
    ACTION_MODES,
    DEFAULT_ACTION_MODE,
    DEFAULT_CLIP_LIMIT,
    check_clip_limit,
    load_controller_config,
)
from anthro_stack.control.clearance import ObjectBox
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.envs import perturb
from anthro_stack.envs.layout import observation_size
from anthro_stack.envs.object_sensor import ObjectSensor
from anthro_stack.envs.observation import ObservationBuilder
from anthro_stack.envs.tasks.base import Task
from anthro_stack.envs.tasks.pick_and_place import PickAndPlace
from anthro_stack.envs.tasks.push import Push
from anthro_stack.randomization import Perturbation, Profile, episode_rng, resolve_profile
from anthro_stack.robot import DEFAULT_ROBOT
from anthro_stack.sim import Scene
from anthro_stack.targets.pybullet import Actuation, PyBulletTarget
from anthro_stack.types import JointCommand

TASKS: dict[str, type[Task]] = {"push": Push, "pick_and_place": PickAndPlace}


class AnthroEnv(gym.Env[dict[str, np.ndarray], np.ndarray]):
    """See the module docstring.

    Args:
        task: ``"push"`` or ``"pick_and_place"``.
        render_mode: ``None`` or ``"rgb_array"`` (PyBullet TinyRenderer, no display needed).
        raw: the paper's action path (IK straight to the motors), for comparison only.
        clip_limit: initial action-clip limit [m per step]; default
            :data:`anthro_stack.config.DEFAULT_CLIP_LIMIT` (a trainer sets its preset's
            schedule between episodes).
        config_path: another controller TOML.
        command_state: append the command layer's state to the observation (the layout's
            ``COMMAND_STATE`` fields: what the guard last wrote against what is measured).
        randomization: a perturbation profile (name in ``controllers/randomization``, a TOML
            path or a :class:`Profile`); default: nominal.
        robot: the robot (a name in ``controllers/robots``); default ``anthro_arm``.
    """

    metadata = {"render_modes": ("rgb_array",), "render_fps": 12}  # noqa: RUF012

    def __init__(
        self,
        task: str = "push",
        render_mode: str | None = None,
        raw: bool = False,
        clip_limit: float | None = None,
        config_path: str | Path | None = None,
        command_state: bool = False,
        randomization: str | Path | Profile | None = None,
        robot: str = DEFAULT_ROBOT,
    ) -> None:
        if task not in TASKS:
            raise ValueError(f"unknown task {task!r}; valid: {', '.join(TASKS)}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r}; valid: None, 'rgb_array'")
        self.config = load_controller_config(Path(config_path) if config_path else None, robot)
        self.task_name = task
        self.task = TASKS[task](self.config.task_region)
        self.render_mode = render_mode
        self.raw = raw
        self.profile = resolve_profile(randomization)
        self.perturbation = Perturbation()
        self._prng = episode_rng(0)
        self.object_sensor: ObjectSensor | None = None
        # (the arm's visual shapes only where frames are rendered: a rebuild is ~3 ms cheaper)
        self.scene = Scene(
            with_cube=True, visuals=render_mode == "rgb_array", robot=self.config.robot
        )
        self._scene_base = self.scene.config
        #: the cube as the command layer keeps the hand off it: where the observation last
        #: put it, at the size the robot believes (the nominal scene's, not a randomized one)
        self._cube_half = (self._scene_base.cube_size / 2,) * 3
        self._object: ObjectBox | None = None
        steps = self.config.rates.physics / self.config.rates.control
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError("rates.physics must be an integer multiple of rates.control")
        self.target = PyBulletTarget(self.scene, physics_steps_per_tick=round(steps))
        self.kin = ArmKinematics(robot=self.config.robot)
        self.observer = ObservationBuilder(task, self.kin, command_state=command_state)
        self.clip_limit = DEFAULT_CLIP_LIMIT if clip_limit is None else clip_limit
        #: how the clip limit acts on actions (reset option ``action_mode``): "scale" - the
        #: action in [-1, 1] times the limit; "clip" - the action in metres, clipped to it
        self.action_mode = DEFAULT_ACTION_MODE
        self.layer: CommandLayer | None = None
        n = observation_size(task, command_state)
        box = gym.spaces.Box
        self.observation_space = gym.spaces.Dict(  # type: ignore[assignment]
            {
                "observation": box(-np.inf, np.inf, (n,), np.float64),
                "achieved_goal": box(-np.inf, np.inf, (3,), np.float64),
                "desired_goal": box(-np.inf, np.inf, (3,), np.float64),
            }
        )
        self.action_space = box(-1.0, 1.0, (4,), np.float32)
        # Push: pads closed; Pick-and-Place: open
        self.start_pose = start_pose(self.config, hand_closed=self.task.gripper_blocked)

    # --- the clip schedule, set by the trainer between episodes ---------------------------
    def set_clip_limit(self, limit: float) -> None:
        """Action Clip Scaling: the limit [m per step] used from the next step on."""
        self.clip_limit = check_clip_limit(limit)
        if self.layer is not None:
            self.layer.set_clip_limit(self.clip_limit)

    # --- gymnasium API -----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"clip_limit", "action_mode"}
        if unknown:
            raise ValueError(
                f"unknown reset option(s) {sorted(unknown)}; valid: clip_limit, action_mode"
            )
        if "clip_limit" in options:
            self.set_clip_limit(float(options["clip_limit"]))
        if "action_mode" in options:
            if options["action_mode"] not in ACTION_MODES:
                raise ValueError(
                    f"action_mode={options['action_mode']!r}; valid: {', '.join(ACTION_MODES)}"
                )
            self.action_mode = str(options["action_mode"])
        randomized = not self.profile.is_nominal
        if randomized:
            if seed is not None:
                self._prng = episode_rng(seed)
            self.perturbation = self.profile.sample(self._prng)
            self.scene.rebuild(self.perturbation.scene_config(self._scene_base))
        else:
            self.scene.rebuild()
        obj, goal = self.task.reset(self.np_random)
        if randomized:
            obj, goal = perturb.on_table(obj, goal, self.scene.config)
            self.task.goal = goal
        self.scene.reset_joints(self.start_pose)
        self.scene.reset_cube(obj)
        if self.render_mode == "rgb_array":  # a ghost sphere, drawn only where frames are
            self.scene.add_goal_marker(goal, 0.025)
        self.target.reset()  # the rebuilt arm starts limp, its clock at 0
        self.target.after_tick.clear()
        self.object_sensor = None
        if randomized:
            perturb.apply_physics(self.perturbation, self.scene)
            actuation = perturb.actuation(self.perturbation, self.target.dt, self.config.robot.name)
            self.target.configure(actuation, self._prng)
            camera = perturb.camera(self.perturbation)
            if not camera.exact:
                self.object_sensor = ObjectSensor(camera, self._true_cube, self._prng)
                self.target.after_tick.append(self.object_sensor)
        elif not self.target.actuation.nominal:
            self.target.configure(Actuation(), self._prng)
        self.layer = CommandLayer(
            self.target,
            self.config,
            kin=self.kin,
            clip_limit=self.clip_limit,
            raw=self.raw,
            action_mode=self.action_mode,
            gripper_blocked=self.task.gripper_blocked,
        )
        self.layer.start()
        obs = self._observation()
        info: dict[str, Any] = {
            "is_success": bool(self.task.is_success(obs["achieved_goal"], goal))
        }
        if randomized:
            info["perturbation"] = self.perturbation.changed()
        return obs, info

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        if self.layer is None:
            raise RuntimeError("step() before reset()")
        # The command layer turns the action into metres (scale or clip, pads closed in Push)
        # and refuses a non-finite one: +-inf is a broken policy, not "full speed".
        report = self.layer.step(np.asarray(action, dtype=float), self._object)
        obs = self._observation()
        success = self.task.is_success(obs["achieved_goal"], self.task.goal)
        reward = float(self.task.reward_of(success))
        info = {
            "is_success": bool(success),
            "status": report.status.name,
            "action_refused": report.refused,
            "action_saturated": report.action_clipped,
            "envelope_clamped": report.envelope_clamped,
            "clearance_clamped": report.clearance_clamped,
            "hand_target": report.hand_target,
        }
        return obs, reward, False, False, info

    def compute_reward(
        self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any
    ) -> np.ndarray:
        """Vectorized sparse reward (HER relabels with it)."""
        return self.task.compute_reward(achieved_goal, desired_goal, info)

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return self.scene.render()

    def close(self) -> None:
        self.scene.close()

    # --- observation -------------------------------------------------------------------------
    def _last_command(self) -> JointCommand | None:
        """What the guard last wrote (its stream state), for command-state observations."""
        if not self.observer.command_state or self.layer is None:
            return None
        return self.layer.written

    def _true_cube(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        pos, quat, lin, ang = self.scene.cube_state()
        return pos, self.scene.euler(quat), lin, ang

    def _observation(self) -> dict[str, np.ndarray]:
        # The robot's path: the hand's state by kinematics from the joint state the target
        # reports (as the runtime does on a real arm), the cube's from PyBullet or its camera.
        state = self.target.read_state()
        true_pos, quat, lin, ang = self.scene.cube_state()
        if self.object_sensor is None:
            pos, rpy = true_pos, self.scene.euler(quat)
        else:
            pos, rpy, lin, ang = self.object_sensor.estimate(self.target.now())
        self._object = ObjectBox(pos.copy(), float(rpy[2]), self._cube_half)
        return {
            "observation": self.observer.build(
                state.position, state.velocity, pos, rpy, lin, ang, command=self._last_command()
            ),
            "achieved_goal": true_pos.copy(),
            "desired_goal": self.task.goal.copy(),
        }
