"""The robot-generic stack on every shipped robot: the envs, the command layer, the guard, the
CAN motor map, the dynamics and the view are built from the robot's file alone."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import anthro_stack.envs  # noqa: F401  (registers the env ids)
from anthro_stack.config import load_controller_config
from anthro_stack.control.clearance import Clearance
from anthro_stack.control.dynamics import InverseDynamics
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.control.visuals import ArmVisuals
from anthro_stack.envs import ENV_IDS
from anthro_stack.envs.expert import ScriptedExpert
from anthro_stack.robot import joint_table, load_robot
from anthro_stack.sim import Scene
from anthro_stack.targets.can.config import load_can_config
from tests.robots import ROBOTS


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("task", ["push", "pick_and_place"])
def test_the_env_of_every_robot_runs_its_expert_through_the_command_layer(robot, task):
    env = gym.make(ENV_IDS[task], robot=robot)
    core = env.unwrapped
    spec = core.config.robot  # type: ignore[attr-defined]
    assert spec.name == robot and core.layer is None  # type: ignore[attr-defined]
    obs, _ = env.reset(seed=4_000_000)
    assert env.observation_space.contains(obs)
    layer = core.layer  # type: ignore[attr-defined]
    assert layer.guard.names == spec.commanded and layer.n_arm == len(spec.arm_joints)
    hand = layer.hand_position(layer.written.position)
    np.testing.assert_array_equal(obs["observation"][:3], hand)
    expert = ScriptedExpert(task, core.clip_limit, spec)  # type: ignore[attr-defined]
    statuses = set()
    for _ in range(40):
        obs, _, _, _, info = env.step(expert.act(obs))
        statuses.add(info["status"])
    # the expert moved the hand towards the cube without a fault
    assert not layer.guard.fault and statuses <= {"OK", "CLAMPED"}, statuses
    cube = obs["observation"][12:15]
    assert np.linalg.norm(obs["observation"][:2] - cube[:2]) < 0.15
    env.close()


@pytest.mark.parametrize("robot", ["panda", "kuka_iiwa", "xarm6"])
def test_a_mimic_finger_is_driven_with_its_leader(robot):
    spec = load_robot(robot)
    with Scene(robot=spec) as scene:
        assert scene.mimic_index == scene.joint_index[spec.gripper.joints[1]]
        q = np.array([*spec.home, 0.03])
        scene.reset_joints(q)
        scene.engage_position_motors(q)
        target = np.array([*spec.home, 0.01])
        for _ in range(240):
            scene.set_position_targets(target, position_gain=0.1, velocity_gain=1.0)
            scene.step()
        lead = scene.client.getJointState(scene.robot, scene.hand_index)[0]
        follow = scene.client.getJointState(scene.robot, scene.mimic_index)[0]
        assert abs(lead - 0.01) < 1e-3 and abs(follow - lead) < 1e-3
        assert scene.positions().shape == (len(spec.commanded),)


@pytest.mark.parametrize("robot", ROBOTS)
def test_every_robot_has_a_motor_map_dynamics_a_view_and_clearance_points(robot):
    cfg = load_controller_config(robot=robot)
    spec = cfg.robot
    can = load_can_config(robot=robot)
    assert tuple(can.motors) == spec.commanded and can.robot == spec
    q = np.array([*spec.home, 0.0])
    tau = InverseDynamics(spec).gravity(q)
    assert tau.shape == q.shape and np.all(np.isfinite(tau)) and np.abs(tau[:-1]).max() > 0.1
    visuals = ArmVisuals(spec)
    assert len(visuals.poses(q)) == len(visuals.shapes) > 0
    clearance = Clearance(ArmKinematics(robot=spec), cfg.clearance)
    assert set(clearance.points.links) == set(cfg.clearance.links)
    # at home every point of the arm is above the table
    assert clearance.min_height(q[:-1], q[-1]) > cfg.clearance.table_height
    # the limits are the URDF's times the robot file's factors, for its commanded joints
    v_urdf = joint_table(spec).max_velocity(spec.commanded)
    np.testing.assert_allclose(cfg.max_velocity, cfg.limits.velocity_factor * v_urdf)


@pytest.mark.parametrize(
    ("robot", "links", "slack"),
    [("panda", ("panda_link5", "panda_leftfinger", "panda_rightfinger"), 5e-4),
     ("kuka_iiwa", ("lbr_iiwa_link_5", "gripper_left_finger", "gripper_right_finger"), 5e-4),
     ("xarm6", ("link3", "link5"), 5e-4),
     # a cylinder's rims are 8 points: between two the rim hangs up to r (1 - cos 22.5 deg)
     ("anthro_arm", ("forearm", "thumb"), 0.035 * (1 - np.cos(np.pi / 8)) + 5e-4)],
)  # fmt: skip
def test_the_clearance_points_reach_as_low_as_pybullets_shapes(robot, links, slack):
    """A link is kept clear as its collision shapes' points (a mesh: its box, grown by its
    ``link_margins``): at random configurations the lowest of them is at or below the lowest
    point of PyBullet's shape of that link (its distance to a plane below), so the clearance
    never lets a shape through the table that its points keep above it. (Links PyBullet keeps
    apart; a fixed child is merged into its parent's shape there.)"""
    import pybullet as p

    from anthro_stack.control.clearance_points import ClearancePoints

    cfg = load_controller_config(robot=robot)
    spec = cfg.robot
    kin = ArmKinematics(robot=spec)
    clearance = Clearance(kin, cfg.clearance)
    margins = cfg.clearance.margins(hand_free=False)
    rng = np.random.default_rng(3)
    with Scene(robot=spec) as scene:
        c = scene.client
        slab = c.createCollisionShape(p.GEOM_BOX, halfExtents=[5.0, 5.0, 0.5])
        floor = c.createMultiBody(0.0, slab, -1, [0.0, 0.0, -2.5])  # its top at z = -2
        for _ in range(8):
            q = kin.lower + (kin.upper - kin.lower) * rng.random(kin.lower.size)
            scene.reset_joints(np.array([*q, 0.02]))
            for link in links:
                pts = ClearancePoints.from_urdf(spec, (link,), (), margins)
                lowest = _lowest(clearance, pts, q, 0.02)
                near = c.getClosestPoints(scene.robot, floor, 10.0, scene.link_index[link])
                shape = min(cp[8] for cp in near) - 2.0
                assert lowest <= shape + slack, (link, lowest, shape)


def _lowest(clearance: Clearance, pts: object, q: np.ndarray, hand: float) -> float:
    """The lowest of ``pts``' points at (q, hand), placed on the clearance model's chain."""
    from anthro_stack.control.clearance_points import point_buffers, point_heights

    model = pts.model  # type: ignore[attr-defined]
    buffers = point_buffers(model.joint.size, clearance.chain.axis.shape[0])
    point_heights(clearance.chain, np.ascontiguousarray(q), hand, model, buffers, False)
    return float(buffers.h.min())


@pytest.mark.parametrize(("robot", "redundancy"), [("anthro_arm", 1), ("xarm6", 0)])
def test_the_ik_says_how_much_null_space_an_arm_has(robot, redundancy):
    from anthro_stack.control.ik import solve_ik

    cfg = load_controller_config(robot=robot)
    kin = ArmKinematics(robot=cfg.robot)
    home = np.array(cfg.robot.home)
    R = cfg.robot.orientation.rotation()
    r = solve_ik(kin, home, kin.frame_position(home), R, cfg.ik)
    assert r.converged and r.redundancy == redundancy
