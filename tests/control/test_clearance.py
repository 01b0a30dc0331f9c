"""Whole-arm clearance: the point model against Pinocchio, the QP against OSQP, and the command
layer's commanded stream above the table under actions that drive the hand into it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
import scipy.sparse as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from anthro_stack.command import CommandLayer
from anthro_stack.config import ClearanceConfig, ConfigError, load_controller_config
from anthro_stack.control.clearance import Clearance, ClearancePoints, solve_qp
from anthro_stack.paths import urdf_path
from anthro_stack.robot import HOME_ARM
from anthro_stack.targets.kinematic import KinematicTarget

CFG = load_controller_config()
DT = 1.0 / CFG.rates.control


@pytest.fixture(scope="module")
def kin():
    from anthro_stack.control.ik import ArmKinematics

    return ArmKinematics()


@pytest.fixture(scope="module")
def clearance(kin):
    return Clearance(kin.chain, CFG.clearance)


def _box_corners_world(model, data, link, origin, size):
    fid = model.getFrameId(link)
    half = np.array(size) / 2
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, -1).T
    return np.array([data.oMf[fid].act(np.array(origin) + s * half) for s in signs])


def test_point_heights_match_pinocchio_on_the_full_model(kin, clearance):
    """Every box corner of the palm and of the thumb pad (which rides on the hand joint), from
    Pinocchio's full 8-joint model, is one of the model's points at the same height."""
    model = pin.buildModelFromUrdf(str(urdf_path()))
    data = model.createData()
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = kin.lower + (kin.upper - kin.lower) * rng.random(7)
        hand = 0.08 * rng.random()
        h = clearance.heights(q, hand).copy()
        pin.forwardKinematics(model, data, np.r_[q, hand])
        pin.updateFramePlacements(model, data)
        for link, origin, size in (
            ("palm", (0, 0, -0.065), (0.08, 0.03, 0.12)),
            ("thumb", (0.01, 0.0475, -0.10), (0.02, 0.065, 0.05)),
        ):
            mine = np.sort(h[np.array(clearance.points.links) == link])
            ref = np.sort(_box_corners_world(model, data, link, origin, size)[:, 2])
            np.testing.assert_allclose(mine, ref, atol=1e-12)


def test_height_jacobian_matches_finite_differences(kin, clearance):
    rng = np.random.default_rng(1)
    for _ in range(10):
        q = kin.lower + (kin.upper - kin.lower) * rng.random(7)
        h = clearance.heights(q, 0.03, jacobian=True).copy()
        J = clearance._Jz.copy()
        eps = 1e-7
        fd = np.array([(clearance.heights(q + eps * e, 0.03) - h) / eps for e in np.eye(7)]).T
        np.testing.assert_allclose(J, fd, atol=2e-6)


def test_points_come_from_the_urdf_collision_shapes():
    pts = ClearancePoints.from_urdf(("forearm", "palm"))
    # a cylinder: two rims of 8 points; a box: 8 corners
    assert pts.links.count("forearm") == 16 and pts.links.count("palm") == 8
    with pytest.raises(ValueError, match=r"clearance\.links: 'ee' has no collision shape"):
        ClearancePoints.from_urdf(("ee",))


def test_config_is_validated():
    with pytest.raises(ConfigError, match=r"clearance.min_height"):
        ClearanceConfig(min_height=1.0)
    with pytest.raises(ConfigError, match=r"clearance\.links"):
        ClearanceConfig(links=())


def test_qp_matches_osqp():
    """QPs shaped like the clearance step's (a rank-6 hand task plus a small regularization,
    clearance rows and joint bounds): the same optimum as OSQP at tight tolerances."""
    import osqp

    rng = np.random.default_rng(2)
    for _ in range(30):
        n, m = 7, int(rng.integers(1, 20))
        J = rng.normal(size=(6, n))
        H = J.T @ J + 1e-4 * np.eye(n)
        g = 0.01 * rng.normal(size=n) * rng.integers(0, 2)
        rows = rng.normal(scale=0.3, size=(m, n))
        feasible = rng.uniform(-0.5, 0.5, size=n)  # inside the bounds |x| <= 1, on every row
        A = np.vstack((rows, np.eye(n), -np.eye(n)))
        b = np.concatenate((rows @ feasible - 0.02 * rng.random(m), -np.ones(n), -np.ones(n)))
        x, ok = solve_qp(H, g, A, b)
        prob = osqp.OSQP()
        prob.setup(
            sp.csc_matrix(np.triu(H)), g, sp.csc_matrix(A), b, np.full(b.size, np.inf),
            verbose=False, eps_abs=1e-10, eps_rel=1e-10, polishing=False, max_iter=200000,
        )  # fmt: skip
        ref = prob.solve(raise_error=True).x
        assert ok
        assert np.all(A @ x >= b - 1e-8)
        objective = 0.5 * x @ H @ x + g @ x
        reference = 0.5 * ref @ H @ ref + g @ ref
        assert objective <= reference + 1e-7 * max(1.0, abs(reference))
        np.testing.assert_allclose(x, ref, atol=1e-4)


def test_qp_reports_an_infeasible_problem():
    _, ok = solve_qp(
        np.eye(2), np.zeros(2), np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([1.0, 0.0])
    )
    assert not ok


def test_project_lifts_a_configuration_out_of_the_table_within_bounds(kin, clearance):
    """Configurations with points below the table come back clear and inside the bounds; the
    hand (the task) moves no more than the clearance needs."""
    rng = np.random.default_rng(3)
    lower, upper = kin.lower + 0.03, kin.upper - 0.03
    tried = 0
    while tried < 20:
        q = lower + (upper - lower) * rng.random(7)
        depth = clearance.min_height(q, 0.02)
        if not -0.03 < depth < -0.002:
            continue
        tried += 1
        J = kin.chain.jacobian(q) * np.r_[np.ones(3), 0.1 * np.ones(3)][:, None]
        q2, ok = clearance.project(q, 0.02, J, lower, upper)
        assert ok, depth
        assert clearance.min_height(q2, 0.02) >= clearance.floor - CFG.clearance.tolerance
        assert np.all(q2 >= lower - 1e-12) and np.all(q2 <= upper + 1e-12)
    q = np.array(HOME_ARM)
    J = kin.chain.jacobian(q)
    assert clearance.project(q, 0.02, J, kin.lower, kin.upper)[0] is not q  # a copy ...
    np.testing.assert_array_equal(clearance.project(q, 0.02, J, kin.lower, kin.upper)[0], q)


downward = st.lists(
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, -0.3), st.floats(-1, 1)),
    min_size=4,
    max_size=10,
)


@settings(
    max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(seq=downward, clip=st.sampled_from([0.05, 0.1, 0.15]))
def test_commanded_stream_stays_above_the_table(kin, clearance, seq, clip):
    """Full-speed actions into the table: every commanded configuration keeps the arm's
    collision points above the table (down to 2 mm: the plan is checked at 25 ms samples).
    Without the clearance step the same streams command the fingers up to 0.2 m into it."""
    start = np.array([*HOME_ARM, 0.005])
    target = KinematicTarget(start, DT)
    layer = CommandLayer(target, CFG, kin=kin, clip_limit=clip, action_mode="scale")
    layer.start()
    for a in seq:
        layer.step(np.array(a))
    lowest = min(clearance.min_height(c.position[:7], c.position[7]) for c in target.commands)
    assert lowest >= clearance.floor - 2e-3


def test_disabled_clearance_lets_the_same_stream_into_the_table(kin, clearance):
    """The counter-test of the above: the stream that the clearance keeps clear goes below the
    table when it is off (so the test above can fail)."""
    seq = [np.array([1.0, -1.0, -1.0, 0.0]), np.array([-1.0, 1.0, -1.0, 0.0])] * 6
    lows = {}
    for enabled in (True, False):
        cfg = dataclasses.replace(
            CFG, clearance=dataclasses.replace(CFG.clearance, enabled=enabled)
        )
        target = KinematicTarget(np.array([*HOME_ARM, 0.005]), DT)
        layer = CommandLayer(target, cfg, kin=kin, clip_limit=0.15, action_mode="scale")
        layer.start()
        for a in seq:
            layer.step(a)
        lows[enabled] = min(
            clearance.min_height(c.position[:7], c.position[7]) for c in target.commands
        )
    assert lows[True] >= clearance.floor - 2e-3
    assert lows[False] < clearance.floor - 0.01, lows
