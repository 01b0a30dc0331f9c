"""The compiled chain kernels agree with Pinocchio, the reference model."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anthro_stack.control.chain import is_rotation, log3
from anthro_stack.control.ik import ArmKinematics
from tests.robots import ROBOT


@pytest.fixture(scope="module")
def kin() -> ArmKinematics:
    return ArmKinematics(robot=ROBOT)


def test_forward_kinematics_and_jacobian_match_pinocchio(kin, rng):
    for _ in range(200):
        q = kin.lower + (kin.upper - kin.lower) * rng.random(7)
        T = kin.frame_pose(q)
        R, p = kin.chain.forward(q)
        np.testing.assert_allclose(R, T.rotation, atol=1e-12)
        np.testing.assert_allclose(p, T.translation, atol=1e-12)
        np.testing.assert_allclose(kin.chain.jacobian(q), kin.frame_jacobian(q), atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(
    axis=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda a: np.linalg.norm(a) > 1e-3),
    angle=st.one_of(
        st.floats(0, np.pi),
        st.sampled_from([0.0, 1e-12, 1e-7, np.pi - 1e-9, np.pi - 1e-5, np.pi]),
    ),
)
def test_log3_inverts_the_exponential_up_to_pi(axis, angle):
    w = np.array(axis) / np.linalg.norm(axis) * angle
    R = pin.exp3(w)
    np.testing.assert_allclose(pin.exp3(log3(R)), R, atol=1e-7)
    assert np.linalg.norm(log3(R)) == pytest.approx(angle, abs=1e-6)


def test_is_rotation_refuses_reflections_and_scaled_matrices():
    R = pin.exp3(np.array([0.3, -0.2, 0.9]))
    assert is_rotation(R, 1e-9)
    assert not is_rotation(R * 1.01, 1e-6)
    assert not is_rotation(R @ np.diag([1.0, 1.0, -1.0]), 1e-6)


@settings(max_examples=200, deadline=None)
@given(q=st.lists(st.floats(-3.2, 3.2), min_size=7, max_size=7))
def test_the_heights_are_the_whole_frames_third_rows_bit_for_bit(kin, q):
    from anthro_stack.control.chain import joint_frames, joint_heights_into

    c, q = kin.chain, np.array(q)
    frames = joint_frames(c, q)
    rows, heights = np.empty((7, 3)), np.empty(7)
    joint_heights_into(c, q, rows, heights, np.empty((3, 3)))
    assert rows.tolist() == frames.R[:, 2].tolist()
    assert heights.tolist() == frames.p[:, 2].tolist()


def _rotations(rng: np.random.Generator) -> list[np.ndarray]:
    """Random rotations, and ones at pitch +-pi/2 (and next to it) and at the half turns."""
    qs = rng.standard_normal((2000, 4))
    out = [pin.Quaternion(*(q / np.linalg.norm(q))).toRotationMatrix() for q in qs]
    for r in np.linspace(-np.pi, np.pi, 9):
        for p in (-np.pi / 2, -np.pi / 2 + 1e-9, 0.0, np.pi / 2 - 1e-9, np.pi / 2):
            for y in np.linspace(-np.pi, np.pi, 9):
                out.append(pin.rpy.rpyToMatrix(r, p, y))
    out += [np.diag(d) for d in ([1.0, 1, 1], [1.0, -1, -1], [-1.0, 1, -1], [-1.0, -1, 1])]
    return [np.ascontiguousarray(R) for R in out]


def test_rotation_rpy_is_pinocchios_matrix_to_rpy_bit_for_bit(rng):
    from anthro_stack.control.chain import rotation_rpy

    out = np.empty(3)
    for R in _rotations(rng):
        reference = np.asarray(pin.rpy.matrixToRpy(R))
        rotation_rpy(R, out)
        assert np.array_equal(out, reference), (R, out, reference)
        assert np.array_equal(np.signbit(out), np.signbit(reference))
