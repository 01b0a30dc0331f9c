"""Whole-arm IK: reaches targets, respects limits, degrades gracefully, validates input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from anthro_stack.config import IKConfig, load_controller_config
from anthro_stack.control.ik import ArmKinematics, IKStatus, solve_ik
from tests.robots import HOME_ARM, ROBOT, ROBOTS, hand_down_rotation

HOME = np.array(HOME_ARM)
#: more iterations and restarts than the command layer's, for cold starts
COLD = dataclasses.replace(IKConfig(), max_iterations=40, max_restarts=6)


def random_pose(kin, rng):
    q = kin.lower + (kin.upper - kin.lower) * rng.random(7)
    return q, kin.frame_pose(q)


@pytest.mark.parametrize("backend", ["auto", "pinocchio"])
def test_reaches_random_reachable_targets_cold(kin, rng, backend):
    ok, options = 0, dataclasses.replace(COLD, backend=backend)
    for _ in range(40):
        _, T = random_pose(kin, rng)
        r = solve_ik(kin, HOME, T.translation, T.rotation, options)
        assert np.all(r.q >= kin.lower) and np.all(r.q <= kin.upper)
        err = np.linalg.norm(kin.frame_pose(r.q).translation - T.translation)
        assert err == pytest.approx(r.position_error, abs=1e-9)
        ok += err < 1e-3
    assert ok >= 39


def test_placo_backend_warm(kin, rng):
    for _ in range(20):
        q, T = random_pose(kin, rng)
        q0 = np.clip(q + rng.normal(0, 0.02, 7), kin.lower, kin.upper)
        r = solve_ik(kin, q0, T.translation, T.rotation, dataclasses.replace(COLD, backend="placo"))
        assert r.backend == "placo"
        assert r.position_error < 1e-3
        assert np.all(r.q >= kin.lower) and np.all(r.q <= kin.upper)


def test_warm_start_takes_few_iterations(kin, rng):
    iterations = []
    for _ in range(30):
        q, T = random_pose(kin, rng)
        q0 = np.clip(q + rng.normal(0, 0.01, 7), kin.lower, kin.upper)
        r = solve_ik(kin, q0, T.translation, T.rotation, COLD)
        assert r.converged
        iterations.append(r.iterations)
    assert np.median(iterations) <= 2


def test_unreachable_target_returns_nearest_in_limits(kin):
    far = np.array([1.5, 0.0, 0.4])  # the arm is 0.55 m from shoulder to wrist
    r = solve_ik(kin, HOME, far, hand_down_rotation(), dataclasses.replace(COLD, max_restarts=2))
    assert r.status in (IKStatus.UNREACHABLE, IKStatus.JOINT_LIMIT)
    assert not r.converged
    assert np.all(np.isfinite(r.q))
    assert np.all(r.q >= kin.lower) and np.all(r.q <= kin.upper)
    # nearest: the hand is stretched towards the target
    p = kin.frame_pose(r.q).translation
    assert np.linalg.norm(p - far) < np.linalg.norm(kin.frame_pose(HOME).translation - far)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_is_refused(kin, bad):
    R = hand_down_rotation()
    with pytest.raises(ValueError, match="target_position must be finite"):
        solve_ik(kin, HOME, np.array([0.3, bad, 0.1]), R)
    with pytest.raises(ValueError, match="q_start must be finite"):
        solve_ik(kin, np.r_[HOME[:6], bad], np.array([0.3, 0.0, 0.1]), R)


def test_bad_rotation_and_shape_are_refused(kin):
    with pytest.raises(ValueError, match="rotation matrix"):
        solve_ik(kin, HOME, np.array([0.3, 0.0, 0.1]), 2 * np.eye(3))
    with pytest.raises(ValueError, match="shape"):
        solve_ik(kin, HOME[:6], np.array([0.3, 0.0, 0.1]), np.eye(3))


def test_unknown_frame_lists_valid_frames():
    with pytest.raises(ValueError, match=r"valid frames: .*ee"):
        ArmKinematics(robot=ROBOT, frame="gripper_tcp")


def test_jacobian_matches_finite_differences(kin, rng):
    """The LOCAL Jacobian used by the solver against d/dq log6(T(q0)^-1 T(q))."""
    for _ in range(5):
        q = kin.lower + 0.1 + (kin.upper - kin.lower - 0.2) * rng.random(7)
        J = pin.computeFrameJacobian(kin.model, kin.data, q, kin.frame_id, pin.LOCAL)
        T0 = kin.frame_pose(q)
        h = 1e-6
        J_fd = np.zeros((6, 7))
        for i in range(7):
            dq = np.zeros(7)
            dq[i] = h
            J_fd[:, i] = pin.log6(T0.actInv(kin.frame_pose(q + dq))).vector / h
        np.testing.assert_allclose(J, J_fd, atol=1e-5)


@pytest.mark.parametrize("robot", ROBOTS)
def test_task_region_reachable_in_the_working_orientation(robot):
    """A grid over the region the tasks sample, up to the highest goal, every robot's
    end-effector in its working orientation."""
    cfg = load_controller_config(robot=robot)
    region = cfg.task_region
    kin = ArmKinematics(robot=cfg.robot)
    R = cfg.robot.orientation.rotation()
    cube_half = 0.025
    failures = []
    q = np.array(cfg.robot.home)
    for x in np.linspace(region.object_low[0], region.object_high[0], 5):
        for y in np.linspace(region.object_low[1], region.object_high[1], 5):
            for z in (
                cube_half,
                cube_half + region.goal_height[0],
                cube_half + region.goal_height[1],
            ):
                r = solve_ik(kin, q, np.array([x, y, z]), R, COLD)
                if not r.converged:
                    failures.append((x, y, z, r.position_error, r.orientation_error))
    assert not failures, failures


def test_seed_library_finds_the_nearest_stored_pose(kin, rng):
    """The grid search returns the same seed as an exhaustive numpy search and, bit for bit,
    what the compiled linear scan returns: for poses the arm reaches, poses between them and
    positions outside the grid's box."""
    from anthro_stack.control.ik import _nearest_row

    lib = kin.seed_library
    for k in range(600):
        q = kin.lower + (kin.upper - kin.lower) * rng.random(7)
        R, p = kin.chain.forward(q)
        if k % 3 == 1:
            p = p + rng.normal(0.0, 0.05, 3)  # off the stored poses
        elif k % 3 == 2:
            p = rng.uniform(-2.0, 2.0, 3)  # anywhere, also outside the grid
        d = np.linalg.norm(lib.features - lib.feature(R, p), axis=1)
        seed, distance = lib.nearest(R, p)
        np.testing.assert_array_equal(seed, lib.configurations[int(np.argmin(d))])
        assert abs(distance - d.min()) < 1e-12
        i, scanned = _nearest_row(lib.features, np.ascontiguousarray(R), p)
        np.testing.assert_array_equal(seed, lib.configurations[i])
        assert distance == scanned
