"""The PyBullet target follows a jerk-limited trajectory with a bounded tracking error."""

from __future__ import annotations

import numpy as np
import pytest

from anthro_stack.command import CommandLayer
from anthro_stack.config import load_controller_config
from anthro_stack.sim import Scene
from anthro_stack.targets.base import TargetError
from anthro_stack.targets.pybullet import PyBulletTarget
from anthro_stack.types import JointCommand
from tests.robots import HOME_ARM

CFG = load_controller_config()

#: This test's run measures max |commanded - measured| of about 0.006 rad on the arm joints
#: and 0.5 mm on the hand; the bounds below leave about 1.7x and 2.5x headroom.
TRACKING_BOUND_ARM = 0.01  # rad
TRACKING_BOUND_HAND = 0.0012  # m


def test_tracking_error_is_bounded(kin):
    with Scene(with_cube=False) as scene:
        q0 = np.array([*HOME_ARM, 0.04])
        scene.reset_joints(q0)
        target = PyBulletTarget(scene)
        layer = CommandLayer(target, CFG, kin=kin, clip_limit=0.1, action_mode="clip")
        layer.start()
        rng = np.random.default_rng(3)
        errors = []
        for _ in range(36):  # 3 s of random 10 cm actions
            layer.act(rng.uniform(-0.1, 0.1, 4))
            for _ in range(CFG.rates.ticks_per_action):
                layer.tick()
                cmd = layer.guard.q
                errors.append(np.abs(cmd - target.read_state().position))
        err = np.array(errors)
        print("max tracking error arm [rad]:", err[:, :7].max(), "hand [m]:", err[:, 7].max())
        assert err[:, :7].max() < TRACKING_BOUND_ARM
        assert err[:, 7].max() < TRACKING_BOUND_HAND


def test_write_while_disabled_raises():
    with Scene() as scene:
        target = PyBulletTarget(scene)
        q = np.array([*HOME_ARM, 0.04])
        with pytest.raises(TargetError, match="disabled"):
            target.write(JointCommand(q, np.zeros(8), np.zeros(8), 0.0))


def test_clock_advances_one_period_per_write():
    with Scene() as scene:
        target = PyBulletTarget(scene, physics_steps_per_tick=2)
        target.enable()
        q = np.array([*HOME_ARM, 0.04])
        for _ in range(3):
            target.write(JointCommand(q, np.zeros(8), np.zeros(8), target.now()))
        assert target.now() == pytest.approx(3 * 2 / 240)


def test_position_motors_are_capped_at_the_urdf_velocity_limits():
    """A +1 rad step target on two arm joints and a full hand stroke: PyBullet's position motor
    would catch up far faster than the joint can (measured 14 rad/s uncapped); once the target
    is enabled, no joint moves faster than its URDF velocity limit."""
    import numpy as np

    from anthro_stack.sim import Scene
    from anthro_stack.targets.pybullet import PyBulletTarget
    from tests.robots import HOME_ARM

    with Scene(with_cube=True) as scene:
        q0 = np.array([*HOME_ARM, 0.04])
        scene.reset_joints(q0)
        target = PyBulletTarget(scene)
        target.enable()
        goal = q0 + np.r_[1.0, 0, 0, 1.0, 0, 0, 0, 0.04]
        peak = np.zeros(8)
        for _ in range(120):
            scene.set_position_targets(goal, 0.1, 1.0)
            scene.step()
            peak = np.maximum(peak, np.abs(scene.joint_states()[1]))
        assert np.all(peak <= scene.max_velocity * (1 + 1e-4)), (
            peak,
            scene.max_velocity,
        )  # solver round-off
        assert peak[0] > 0.9 * scene.max_velocity[0]  # it does move, at the cap
