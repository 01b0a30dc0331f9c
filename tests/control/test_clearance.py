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
from anthro_stack.control.clearance import Clearance, ObjectBox
from anthro_stack.control.clearance_path import box_overlaps_prism
from anthro_stack.control.clearance_points import ClearancePoints
from anthro_stack.control.clearance_qp import solve_qp
from anthro_stack.targets.kinematic import KinematicTarget
from tests.robots import HOME_ARM, ROBOT, urdf_path

CFG = load_controller_config()
LINKS = CFG.clearance.links
DT = 1.0 / CFG.rates.control


@pytest.fixture(scope="module")
def kin():
    from anthro_stack.control.ik import ArmKinematics

    return ArmKinematics(robot=ROBOT)


@pytest.fixture(scope="module")
def clearance(kin):
    return Clearance(kin, CFG.clearance)


def _box_corners_world(model, data, link, origin, size):
    fid = model.getFrameId(link)
    half = np.array(size) / 2
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, -1).T
    return np.array([data.oMf[fid].act(np.array(origin) + s * half) for s in signs])


@pytest.mark.parametrize("keepout", [False, True])
def test_point_positions_match_pinocchio_on_the_full_model(
    kin, off_clearance, keepout_clearance, keepout
):
    """From Pinocchio's full 8-joint model: every box corner of the palm and of the thumb pad
    (which rides on the hand joint) is one of the model's points, in x, y and height, and
    every other point of those links lies on its box's faces (with the keep-out from the cube
    on, the grid on their faces; off, the corners alone)."""
    clearance = keepout_clearance if keepout else off_clearance
    model = pin.buildModelFromUrdf(str(urdf_path()))
    data = model.createData()
    rng = np.random.default_rng(0)
    links = np.array(clearance.points.links)
    for _ in range(20):
        q = kin.lower + (kin.upper - kin.lower) * rng.random(7)
        hand = 0.08 * rng.random()
        h = clearance.heights(q, hand).copy()
        xyz = np.c_[clearance.work.points.xy, h]
        pin.forwardKinematics(model, data, np.r_[q, hand])
        pin.updateFramePlacements(model, data)
        for link, origin, urdf_size in (
            ("palm", (0, 0, -0.065), (0.08, 0.03, 0.12)),
            ("thumb", (0.01, 0.0475, -0.10), (0.02, 0.065, 0.05)),
        ):
            # the URDF's box, grown by the model's margins (clearance.link_margins)
            size = tuple(x + 2 * clearance.margins.get(link, 0.0) for x in urdf_size)
            mine = xyz[links == link]
            corners = _box_corners_world(model, data, link, origin, size)
            for c in corners:
                assert np.min(np.abs(mine - c).max(axis=1)) < 1e-12
            local = np.array([data.oMf[model.getFrameId(link)].actInv(x) for x in mine])
            d = np.abs(local - origin) - np.array(size) / 2
            assert d.max() < 1e-12  # inside the box ...
            assert np.all(np.abs(d).min(axis=1) < 1e-12)  # ... on one of its faces
        assert (links == "palm").sum() == (90 if keepout else 8)
        assert (links == "forearm").sum() == 2 * 8


def test_height_jacobian_matches_finite_differences(kin, clearance):
    rng = np.random.default_rng(1)
    for _ in range(10):
        q = kin.lower + (kin.upper - kin.lower) * rng.random(7)
        h = clearance.heights(q, 0.03, jacobian=True).copy()
        J = clearance.work.points.Jz.copy()
        eps = 1e-7
        fd = np.array([(clearance.heights(q + eps * e, 0.03) - h) / eps for e in np.eye(7)]).T
        np.testing.assert_allclose(J, fd, atol=2e-6)


_COUNT_WARMUPS = """
from anthro_stack.config import load_controller_config
from anthro_stack.control.clearance import Clearance
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.robot import load_robot

calls = []
warm = Clearance._compile_kernels
Clearance._compile_kernels = lambda self, n: (calls.append(n), warm(self, n))
kin_, config = ArmKinematics(robot=load_robot()), load_controller_config().clearance
for _ in range(3):
    Clearance(kin_, config)
print(len(calls))
"""


def test_the_first_instance_compiles_every_kernel_the_next_ones_call(clearance):
    """The kernels of ``_KERNELS`` are compiled (or loaded) by the first instance, so the
    next ones, built every episode, warm nothing up again. In a new process, which loads the
    kernels from numba's cache (this one compiled them): a kernel that only compiled code
    calls has no signature of its own there, and a check on it would warm up every time."""
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", _COUNT_WARMUPS], capture_output=True, text=True, check=True
    )
    assert out.stdout.split()[-1] == "1"


def test_points_come_from_the_urdf_collision_shapes():
    pts = ClearancePoints.from_urdf(ROBOT, ("forearm", "palm"))
    # a cylinder: two rims of 8 points; a box: 8 corners
    assert pts.links.count("forearm") == 16 and pts.links.count("palm") == 8
    with pytest.raises(ValueError, match=r"clearance\.links: 'ee' has no collision shape"):
        ClearancePoints.from_urdf(ROBOT, ("ee",))


def test_config_is_validated():
    with pytest.raises(ConfigError, match=r"clearance.min_height"):
        ClearanceConfig(links=LINKS, object_links=(), min_height=1.0)
    with pytest.raises(ConfigError, match=r"clearance\.links"):
        ClearanceConfig(links=(), object_links=())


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


#: the controller config with the hand's keep-out from the cube switched on
KEEPOUT = dataclasses.replace(
    CFG,
    clearance=dataclasses.replace(
        CFG.clearance, object_links=("palm", "fingers", "finger_pad", "thumb")
    ),
)


@pytest.fixture(scope="module")
def keepout_clearance(kin):
    return Clearance(kin, KEEPOUT.clearance)


@pytest.fixture(scope="module")
def off_clearance(kin):
    """The clearance with no keep-out from the cube (the table alone)."""
    return Clearance(kin, dataclasses.replace(CFG.clearance, object_links=()))


def _cube_under_the_hand(layer, start):
    """A 5 cm cube on the table right under the hand at ``start``."""
    x, y, _ = layer.hand_position(start)
    return ObjectBox(np.array([x, y, 0.025]), 0.3, (0.025, 0.025, 0.025))


@pytest.mark.parametrize("with_object", [True, False])
def test_the_hand_does_not_land_on_the_cube_from_above(kin, keepout_clearance, with_object):
    """Full-speed actions straight down onto a cube under the hand: with the cube passed to the
    layer no hand point over its footprint goes below its top (down to 2 mm: 25 ms path
    samples); without it (the counter-test) the hand goes 3 cm and more into the cube."""
    start = np.array([*HOME_ARM, 0.005])
    target = KinematicTarget(start, DT)
    layer = CommandLayer(target, KEEPOUT, kin=kin, clip_limit=0.05, action_mode="scale")
    layer.start()
    clearance = keepout_clearance
    cube = _cube_under_the_hand(layer, start)
    keepout = clearance.keepout(start[:7], start[7], cube)
    assert keepout.above.sum() == clearance.object_points.sum()  # the whole hand is above
    for _ in range(12):
        layer.step(np.array([0.0, 0.0, -1.0, 0.0]), cube if with_object else None)
    deepest = max(
        clearance.violation(c.position[:7], c.position[7], keepout) for c in target.commands
    )
    if with_object:
        assert deepest <= 2e-3
        assert layer.hand_position(target.commands[-1].position)[2] > 0.05  # it stopped above
    else:
        assert deepest > 0.03


def _on_a_table_under(kin, top: float) -> Clearance:
    """The keep-out clearance with the table where a 5 cm cube whose top is at ``top`` rests."""
    return Clearance(kin, dataclasses.replace(KEEPOUT.clearance, table_height=top - 0.05))


def test_points_beside_the_cube_are_not_kept_off_it(kin, off_clearance, keepout_clearance):
    """A point below the cube's top when a command starts is beside the cube, not over it
    (pads that push or grasp it): only the table is its floor. One above it is kept off. With
    no ``object_links`` nothing is."""
    off = off_clearance
    clearance = keepout_clearance
    q, hand = np.array(HOME_ARM), 0.005
    h = clearance.heights(q, hand).copy()
    lowest, highest = h[clearance.object_points].min(), h[clearance.object_points].max()
    x, y = clearance.work.points.xy[clearance.object_points][0]
    for top, flagged in ((highest + 0.01, 0), (lowest - 0.01, clearance.object_points.sum())):
        cube = ObjectBox(np.array([x, y, top - 0.025]), 0.0, (0.025, 0.025, 0.025))
        keepout = _on_a_table_under(kin, top).keepout(q, hand, cube)
        assert keepout.above.sum() == flagged
    assert not keepout.above[~clearance.object_points].any()  # the forearm is not kept off
    assert clearance.keepout(q, hand, None) is clearance.no_object
    assert off.keepout(q, hand, cube) is off.no_object


def test_a_lifted_cube_is_in_the_hand_not_kept_off(kin):
    """The keep-out holds for a cube resting on the table. The same cube lifted more than
    ``object_resting_height`` off it is in the hand: a keep-out that rose with it would push
    the hand up after it (the Pick-and-Place expert's hand rose from the goal at 0.09 m to
    0.29 m on seed 1001), so nothing keeps off it."""
    q, hand = np.array(HOME_ARM), 0.005
    probe = _on_a_table_under(kin, 0.05)
    h = probe.heights(q, hand).copy()
    top = h[probe.object_points].min() - 0.01  # every hand point starts above it
    x, y = probe.work.points.xy[probe.object_points][0]
    cube = ObjectBox(np.array([x, y, top - 0.025]), 0.0, (0.025, 0.025, 0.025))
    resting = _on_a_table_under(kin, top)
    assert resting.keepout(q, hand, cube).above.sum() == resting.object_points.sum()
    lift = resting.config.object_resting_height + 0.002
    lifted = Clearance(kin, dataclasses.replace(resting.config, table_height=top - 0.05 - lift))
    assert lifted.keepout(q, hand, cube) is lifted.no_object


def test_a_link_margin_grows_that_links_points_on_every_side():
    """``link_margins`` moves each corner of the thumb's box 2 mm out along each of the box's
    axes (its points keep 2 mm more off the table); the other links' points stay."""
    plain = ClearancePoints.from_urdf(ROBOT, ("palm", "thumb"))
    grown = ClearancePoints.from_urdf(ROBOT, ("palm", "thumb"), (), {"thumb": 0.002})
    palm = np.array(plain.links) == "palm"
    np.testing.assert_array_equal(grown.model.local[palm], plain.model.local[palm])
    thumb = plain.model.local[~palm]
    center = thumb.mean(axis=0)
    # the joint frame and the box's axes differ, so compare distances from the box's centre:
    # each corner moves by 2 mm along each of the 3 box axes, sqrt(3) * 2 mm in all
    moved = np.linalg.norm(grown.model.local[~palm] - center, axis=1) - np.linalg.norm(
        thumb - center, axis=1
    )
    assert np.all(moved > 0.001) and np.all(moved < 0.0035)


def test_free_hand_margins_grow_the_thumb_only_where_the_hand_may_open(kin):
    """Pick-and-place's command layer (the hand free) keeps the thumb ``free_hand_link_margins``
    more off the table; Push's (pads held closed) has the URDF's thumb; the config's margins
    are the ones in force."""
    cfg = load_controller_config()
    extra = cfg.clearance.free_hand_link_margins.get("thumb", 0.0)
    assert extra > 0.0  # shipped on
    layers = {
        blocked: CommandLayer(
            KinematicTarget(np.r_[HOME_ARM, 0.04], 1 / 240),
            cfg,
            kin=kin,
            gripper_blocked=blocked,
            action_mode="clip",
        )
        for blocked in (True, False)
    }
    push, pnp = layers[True].clearance, layers[False].clearance
    assert push is not None and pnp is not None
    assert push.margins.get("thumb", 0.0) == cfg.clearance.link_margins.get("thumb", 0.0)
    assert pnp.margins["thumb"] == pytest.approx(push.margins.get("thumb", 0.0) + extra)
    q, hand = np.array(HOME_ARM), 0.04
    lowest = [c.heights(q, hand)[np.array(c.points.links) == "thumb"].min() for c in (push, pnp)]
    assert lowest[0] - extra * 1.7 < lowest[1] < lowest[0] - extra * 0.99


def test_link_margins_name_clearance_links_and_stay_small():
    with pytest.raises(ConfigError, match=r"clearance.link_margins: wrist not in clearance.links"):
        ClearanceConfig(links=LINKS, object_links=(), link_margins={"wrist": 0.002})
    with pytest.raises(ConfigError, match=r"clearance.link_margins.thumb must be in \[0, 0.02\] m"):
        ClearanceConfig(links=LINKS, object_links=(), link_margins={"thumb": -0.001})
    with pytest.raises(ConfigError, match=r"clearance.free_hand_link_margins: wrist not in"):
        ClearanceConfig(links=LINKS, object_links=(), free_hand_link_margins={"wrist": 0.002})


def test_object_links_must_be_clearance_links():
    with pytest.raises(ConfigError, match=r"clearance.object_links: wrist"):
        ClearanceConfig(links=LINKS, object_links=("palm", "wrist"))


def test_box_prism_overlap_matches_coal():
    """The exact box test of the keep-out against coal's collision check, on random boxes
    around a cube-sized prism (about a quarter of them overlap)."""
    import coal
    from scipy.spatial.transform import Rotation

    transform = getattr(coal, "Transform3s", None) or coal.Transform3f
    rng = np.random.default_rng(0)
    overlaps = 0
    for _ in range(500):
        Ra = Rotation.random(random_state=int(rng.integers(1 << 31))).as_matrix()
        ca = rng.uniform([-0.1, -0.1, 0.0], [0.1, 0.1, 0.15])
        a = rng.uniform(0.005, 0.06, 3)
        yaw, (hu, hv), top = rng.uniform(-np.pi, np.pi), rng.uniform(0.01, 0.04, 2), 0.05
        box = np.array([0.0, 0.0, np.cos(yaw), np.sin(yaw), hu, hv, top])
        mine = box_overlaps_prism(Ra, ca, a, box, top, 1.0)
        result = coal.CollisionResult()
        coal.collide(
            coal.Box(*(2 * a)), transform(Ra, ca), coal.Box(2 * hu, 2 * hv, 1.0),
            transform(Rotation.from_euler("z", yaw).as_matrix(), np.array([0, 0, top - 0.5])),
            coal.CollisionRequest(), result,
        )  # fmt: skip
        assert mine == result.isCollision()
        overlaps += mine
    assert 50 < overlaps < 450


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    dq=st.lists(st.floats(-0.4, 0.4), min_size=7, max_size=7),
    hand=st.floats(0.0, 0.08),
    cube_xy=st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05)),
    with_previous=st.booleans(),
)
def test_the_start_state_is_min_height_and_keepout_in_one(
    kin, keepout_clearance, dq, hand, cube_xy, with_previous
):
    """``Clearance.start`` (one compiled pass) gives what the kernels give one by one: the
    lowest point's height, and the floors of ``keepout``'s rule (above the object's top by
    ``object_min_height`` less the tolerance, or above it before and still over its
    footprint), previous floors included."""
    from anthro_stack.control.clearance import over_footprint
    from anthro_stack.control.clearance_path import box_state

    clearance, cfg = keepout_clearance, keepout_clearance.config
    q = np.array(HOME_ARM) + np.array(dq)
    x, y, _ = kin.frame_position(q)
    cube = ObjectBox(np.array([x + cube_xy[0], y + cube_xy[1], 0.025]), 0.2, (0.025,) * 3)
    previous = clearance.keepout(np.array(HOME_ARM), 0.005, cube) if with_previous else None
    lowest, keepout = clearance.start(q, hand, cube, previous)
    h = clearance.heights(q, hand).copy()
    assert lowest == h.min()
    top = 0.025 + 0.025
    box = [cube.center[0], cube.center[1], np.cos(0.2), np.sin(0.2)]
    box += [0.025 + cfg.object_margin] * 2 + [top]
    assert keepout.box.tolist() == box
    level = top + cfg.object_min_height - cfg.tolerance
    b, c = clearance.object_boxes, clearance.chain
    box_lowest, over = np.empty(b.joint.size), np.empty(b.joint.size, dtype=bool)
    box_state(c, q, hand, b, np.array(box), box_lowest, over)
    above, boxes_above = clearance.object_points & (h >= level), box_lowest >= level
    if previous is not None:
        over_points = np.empty(h.size, dtype=bool)
        over_footprint(clearance.work.points.xy, np.array(box), over_points)
        above |= previous.above & over_points
        boxes_above |= previous.boxes_above & over
    assert keepout.above.tolist() == above.tolist()
    assert keepout.boxes_above.tolist() == boxes_above.tolist()


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    dq=st.lists(st.floats(-0.6, 0.6), min_size=7, max_size=7),
    hand=st.floats(0.0, 0.08),
    floor_offset=st.sampled_from([-0.05, -1e-12, 0.0, 1e-12, 0.05]),
    top_offset=st.sampled_from([-0.05, -1e-12, 0.0, 1e-12, 0.05]),
    flagged=st.lists(st.booleans(), min_size=4, max_size=4),
)
def test_the_bounded_configuration_test_decides_as_every_point_and_box_would(
    kin, keepout_clearance, dq, hand, floor_offset, top_offset, flagged
):
    """``configuration_clear`` skips shapes and boxes by bounds: its answer is the answer of
    every corner's height against the floor and every flagged box's exact test against the
    object, also with the floor at the lowest corner itself or one rounding step off it, and
    the object's top at the lowest flagged box's."""
    from anthro_stack.control.chain import joint_frames
    from anthro_stack.control.clearance_path import configuration_clear, path_buffers
    from anthro_stack.control.clearance_points import box_world, point_buffers, point_heights

    clearance, cfg = keepout_clearance, keepout_clearance.config
    c, pts, b = clearance.chain, clearance.corners.model, clearance.object_boxes
    assert b.joint.size == len(flagged)  # (the hand's four boxes keep off the object)
    q = np.array(HOME_ARM) + np.array(dq)
    out = point_buffers(pts.joint.size, 7)
    point_heights(c, q, hand, pts, out, False)
    h = out.h
    floor = float(h.min() + floor_offset)
    if floor_offset == 1e-12:  # just above the lowest corner: that corner is below the floor
        floor = float(np.nextafter(h.min(), np.inf))
    frames = joint_frames(c, q)
    Ra, ca, lowest, worlds = np.empty((3, 3)), np.empty(3), [], []
    for k in range(b.joint.size):
        box_world(frames, b, k, hand, Ra, ca)
        worlds.append((Ra.copy(), ca.copy()))
        lowest.append(ca[2] - np.abs(Ra[2]) @ b.half[k])
    x, y, _ = kin.frame_position(q)
    above = np.array(flagged)
    top = min((lo for lo, f in zip(lowest, flagged, strict=True) if f), default=0.05) + top_offset
    box = np.array([x, y, np.cos(0.3), np.sin(0.3), 0.04, 0.04, top + cfg.tolerance])
    expected = bool((h >= floor).all()) and not any(
        f and box_overlaps_prism(Ra, ca, b.half[k], box, box[6] - cfg.tolerance, 1.0)
        for k, (f, (Ra, ca)) in enumerate(zip(flagged, worlds, strict=True))
    )
    check = clearance.path_args(floor, clearance.no_object)._replace(
        floor=floor, box=box, boxes_above=above
    )
    got = configuration_clear(np.r_[q, hand], check, path_buffers(7))
    assert got == expected
