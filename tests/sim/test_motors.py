"""The torque-driven plants keep the hand's lead screw: the MIT law (``MitMotors``) and the HIL
rig's position plant (``Scene.drive_motors``) move the nut, and a load cannot backdrive it."""

from __future__ import annotations

import numpy as np
import pybullet as p

from anthro_stack.sim import Scene
from anthro_stack.sim.motors import MitMotors
from tests.robots import HOME_ARM

DT = 1.0 / 240.0
Q0 = np.array([*HOME_ARM, 0.04])


def _push_pad(scene: Scene, force: float) -> None:
    p.applyExternalForce(
        scene.robot, scene.hand_index, [force, 0.0, 0.0], [0.0, 0.0, 0.0], p.LINK_FRAME,
        physicsClientId=scene._cid,
    )  # fmt: skip


def _mit(scene: Scene) -> tuple[MitMotors, np.ndarray, np.ndarray]:
    scene.reset_joints(Q0)
    scene.release_motors()
    motors = MitMotors(scene, scene.effort)
    kp, kd = 0.5 * motors.kp_cap, 0.5 * motors.kd_cap
    kp[-1], kd[-1] = 100.0, 1.0  # the hand motor on (its gains do not set the pad's stiffness)
    return motors, kp, kd


def _mit_pad_under_load(force: float, hand_on: bool = True) -> float:
    """The MIT plant holding Q0, ``force`` [N] pushing the thumb pad open for 0.2 s (a push
    applies for one physics step, so each substep gets it): where the pad ended [m]."""
    with Scene() as scene:
        motors, kp, kd = _mit(scene)
        if not hand_on:
            kp[-1] = kd[-1] = 0.0
        zero = np.zeros(8)
        for _ in range(48):
            step = scene.step

            def pushed_step(step=step) -> None:
                _push_pad(scene, force)
                step()

            scene.step = pushed_step  # type: ignore[method-assign]
            motors.advance(Q0, zero, kp, kd, zero, DT)
            del scene.step
        return float(scene.joint_states()[0][-1])


def test_the_mit_hand_holds_a_cube_impact_force_as_a_lead_screw_does():
    """100 N on the pad (the cube's impacts measured 90-100 N) moves it less than 1 mm under
    the MIT law, with the hand's motor on and with it limp (no commands): the screw holds."""
    assert abs(_mit_pad_under_load(100.0) - 0.04) < 0.001
    assert abs(_mit_pad_under_load(100.0, hand_on=False) - 0.04) < 0.001


def test_the_mit_hand_follows_its_command_at_the_screw_speed():
    """A 30 mm close under the MIT law: the pad gets there, never faster than the nut (the
    hand's URDF speed, with 5 % for PyBullet's motor)."""
    with Scene() as scene:
        motors, kp, kd = _mit(scene)
        target = Q0.copy()
        target[-1] = 0.01
        zero = np.zeros(8)
        peak = 0.0
        for _ in range(120):  # 0.5 s; the close takes 0.03 / 0.12 = 0.25 s
            motors.advance(target, zero, kp, kd, zero, DT)
            peak = max(peak, abs(float(scene.joint_states()[1][-1])))
        assert abs(float(scene.joint_states()[0][-1]) - 0.01) < 0.001
        assert 0.5 * scene.max_velocity[-1] < peak <= 1.05 * scene.max_velocity[-1]
        assert not motors.capped[-1]


def test_the_rig_position_plant_holds_the_pad_through_the_screw():
    """The HIL rig's position plant (``drive_motors``, the hand's torque cap from the CAN
    config far below 100 N): the pad holds 100 N too, active or without commands."""
    for active_hand in (True, False):
        with Scene() as scene:
            scene.reset_joints(Q0)
            active = np.ones(8, dtype=bool)
            active[-1] = active_hand
            for _ in range(48):
                scene.drive_motors(Q0, np.zeros(8), np.full(8, 5.0), active)
                _push_pad(scene, 100.0)
                scene.step()
                scene.joint_states()
            assert abs(float(scene.joint_states()[0][-1]) - 0.04) < 0.001, active_hand
