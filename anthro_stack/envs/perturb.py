"""One episode's :class:`~anthro_stack.randomization.Perturbation` turned into the pieces it acts
on: the scene's physics, the PyBullet target's :class:`Actuation` and the cube camera. Used by
the env (training, ``eval``, ``robustness``) and by the CAN deployment alike."""

from __future__ import annotations

from functools import cache

import numpy as np

from anthro_stack.envs.object_sensor import CameraModel
from anthro_stack.randomization import Perturbation
from anthro_stack.sim import Scene, SceneConfig
from anthro_stack.targets.can.config import JointSpaceMotor, load_can_config
from anthro_stack.targets.pybullet import Actuation


@cache
def _motors(robot: str) -> tuple[JointSpaceMotor, ...]:
    """The motors of ``robot``'s CAN motor map in joint units, in joint order."""
    return tuple(m.joint_space() for m in load_can_config(robot=robot).motors.values())


def actuation(p: Perturbation, tick: float, robot: str) -> Actuation:
    """The target's actuation and sensing under ``p`` for ``robot`` (a name in
    ``controllers/robots``: its motors); ``tick`` is the control period [s]."""
    noisy = p.encoder_position_noise_std > 0 or p.encoder_velocity_noise_std > 0
    motors = (
        _motors(robot) if (p.motor_model == "mit_pd" or p.encoder_quantization > 0 or noisy) else ()
    )
    grid: dict[str, tuple[float, ...] | None] = {
        "position_step": None,
        "position_origin": None,
        "velocity_step": None,
        "velocity_origin": None,
    }
    if p.encoder_quantization > 0:
        k = p.encoder_quantization
        grid = {
            "position_step": tuple(m.position_step * k for m in motors),
            "position_origin": tuple(m.position_origin for m in motors),
            "velocity_step": tuple(m.velocity_step * k for m in motors),
            "velocity_origin": tuple(m.velocity_origin for m in motors),
        }
    gains: dict[str, tuple[float, ...] | None] = {"kp": None, "kd": None, "max_torque": None}
    if p.motor_model == "mit_pd":
        gains = {
            "kp": tuple(m.kp * p.motor_kp_scale for m in motors),
            "kd": tuple(m.kd * p.motor_kd_scale for m in motors),
            "max_torque": tuple(m.max_torque for m in motors),
        }
    return Actuation(
        latency_ticks=round(p.command_latency / tick),
        tick_jitter_std=p.command_tick_jitter_std,
        motor=p.motor_model,
        friction=p.dynamics_joint_friction,
        # the encoders sit on the motors: joint noise = motor-side noise / transmission
        position_noise_std=(
            tuple(p.encoder_position_noise_std * m.joint_per_motor for m in motors)
            if p.encoder_position_noise_std > 0
            else None
        ),
        velocity_noise_std=(
            tuple(p.encoder_velocity_noise_std * m.joint_per_motor for m in motors)
            if p.encoder_velocity_noise_std > 0
            else None
        ),
        **gains,
        **grid,
    )


def camera(p: Perturbation) -> CameraModel:
    return CameraModel(
        rate=p.object_rate,
        delay=p.object_delay,
        position_noise_std=p.object_position_noise_std,
        orientation_noise_std=p.object_orientation_noise_std,
    )


def apply_physics(p: Perturbation, scene: Scene) -> None:
    """The arm's link and joint changes on a freshly built scene (the cube and the table come
    with the scene's config, :meth:`Perturbation.scene_config`)."""
    scene.scale_arm_dynamics(
        p.dynamics_link_mass_scale, p.dynamics_link_inertia_scale, p.dynamics_joint_damping_scale
    )


def on_table(
    obj: np.ndarray, goal: np.ndarray, scene: SceneConfig
) -> tuple[np.ndarray, np.ndarray]:
    """A task's nominal cube start and goal on the episode's table: the cube rests on the real
    table top, goals are set relative to it."""
    obj = np.array([obj[0], obj[1], scene.table_height + scene.cube_size / 2])
    return obj, goal + np.array([0.0, 0.0, scene.table_height])
