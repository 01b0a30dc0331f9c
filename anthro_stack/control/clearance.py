r"""Whole-arm clearance: points on the arm's collision shapes stay above the table.

The workspace box bounds only the hand *target*. The joints between two targets, an IK answer
that does not converge (and restarts on another branch), or the wrist turning under the hand
can still put the forearm, the palm or the pads into the table; PyBullet then pushes back with
100-200 N and the motors catch up after the contact faster than any limit. This module keeps
the *commanded* configuration clear, in two steps the command layer runs after the IK:

1. :meth:`Clearance.project` - a QP step on the IK answer :math:`q`:

   .. math::
       \min_{\Delta q}\ \tfrac12 \|W J(q)\,\Delta q\|^2 + \tfrac{\mu}{2} \|\Delta q\|^2
       \quad\text{s.t.}\quad h_i(q) + J_{z,i}(q)\,\Delta q \ge h_{min},\quad
       q_{lo} \le q + \Delta q \le q_{hi}

   with :math:`J` the hand's 6-D Jacobian weighted like the IK's pose task (so the arm lifts
   itself through its redundancy first and moves the hand only as much as it must),
   :math:`h_i` the height of clearance point *i* and :math:`J_{z,i}` its row of the point
   Jacobian (z component). Re-linearized until every point is clear (a few iterations).
2. :meth:`Clearance.path_clear` - the command layer samples the jerk-limited plan from the
   commanded state to the target (Ruckig's, including the momentum it starts with, not a
   straight line); a target whose plan would cross the floor is pulled back, by bisection,
   towards the previous target, whose plan was checked to its end - so the arm always keeps a
   clear way to rest.

The points are the corners of the collision boxes and rims of the collision cylinders of the
configured links, read from the URDF (the one model every backend loads). The thumb pad rides
on the hand joint; its points move with the hand opening. Heights and Jacobians come from
compiled kernels on the IK's chain (:mod:`anthro_stack.control.chain`), checked against
Pinocchio in the tests; the QP is solved exactly as a least-distance program (compiled
Lawson-Hanson NNLS on the 7 joints), checked against OSQP in the tests; at this size it is
faster than a call through OSQP's Python interface (``anthro-stack bench ik`` times both).

Units: m, rad; heights in the base frame.
"""

from __future__ import annotations

import functools
import itertools
import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numba import njit

from anthro_stack.config import ClearanceConfig
from anthro_stack.control.chain import (
    Chain,
    JointFrames,
    frame_buffers,
    joint_frames,
    joint_frames_into,
    joint_heights_into,
)
from anthro_stack.paths import urdf_path
from anthro_stack.robot import ARM_JOINTS, HAND_JOINT

#: points around a collision cylinder's rim, at each end
RIM_POINTS = 8
#: a joint closer than this to a bound gets that bound as a row of the clearance QP [rad]
BOUND_BAND = 0.2
#: spacing of the points on the faces of the boxes that keep off an object [m]: at most the
#: 5 cm cube's half-width, so an edge or a face that reaches over the cube's footprint (grown
#: by ``object_margin``) by more than that has a point over it
SURFACE_SPACING = 0.02


class PointsModel(NamedTuple):
    """Points fixed to the arm's links, each in the frame of the arm joint that carries it, as
    the kernels take them.

    Attributes:
        joint: (m,) index in the 7-joint chain of the joint whose frame holds the point.
        local: (m, 3) the point in that joint's frame at hand opening 0 [m].
        hand_direction: (m, 3) its displacement per metre of hand opening, in the same frame
            (zero for points not on the hand joint's child link).
        group_start: (g + 1,) the points of one collision shape are ``group_start[i]`` up to
            ``group_start[i + 1]`` (one joint and one hand direction each).
        group_center: (g, 3) each shape's points' mean in the joint's frame at hand opening 0
            [m]; group_radius: (g,) their largest distance from it [m] (a sphere that holds
            them: a cheap lower bound of their heights, :func:`configuration_clear`).
    """

    joint: np.ndarray
    local: np.ndarray
    hand_direction: np.ndarray
    group_start: np.ndarray
    group_center: np.ndarray
    group_radius: np.ndarray


@dataclass(frozen=True)
class ClearancePoints:
    """Points fixed to the arm's links (the URDF's collision shapes).

    Attributes:
        links: (m,) name of each point's link.
        model: the points' arrays (:class:`PointsModel`).
    """

    links: tuple[str, ...]
    model: PointsModel

    @classmethod
    def from_urdf(
        cls,
        links: tuple[str, ...],
        surface_links: tuple[str, ...] = (),
        margins: Mapping[str, float] | None = None,
    ) -> ClearancePoints:
        """The corners of each link's collision boxes and the end rims of its cylinders; for
        ``surface_links``, the boxes' whole surfaces at :data:`SURFACE_SPACING` (a box wider
        than an object can straddle it with every corner outside its footprint). A link in
        ``margins`` has its shapes grown by that much on every side [m]. The URDF is read once
        per process and arguments (an env builds a command layer every reset); the arrays are
        read-only."""
        return _points_from_urdf(
            tuple(links), tuple(surface_links), tuple(sorted((margins or {}).items()))
        )


def _read_only(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


@functools.lru_cache(maxsize=16)
def _points_from_urdf(
    links: tuple[str, ...], surface_links: tuple[str, ...], margins: tuple[tuple[str, float], ...]
) -> ClearancePoints:
    path = urdf_path()
    model = pin.buildModelFromUrdf(str(path))
    shapes = _collision_shapes(path, frozenset(surface_links), dict(margins))
    names, joints, local, direction, starts = [], [], [], [], [0]
    for link in links:
        joint, to_joint, d = _mount(model, path, link, shapes)
        for origin, corners in shapes[link]:
            for c in corners:
                names.append(link)
                joints.append(joint)
                local.append(to_joint.act(origin.act(c)))
                direction.append(d)
            starts.append(len(names))
    local_a = np.ascontiguousarray(local, dtype=np.float64).reshape(-1, 3)
    groups = [local_a[a:b] for a, b in itertools.pairwise(starts)]
    centers = np.array([g.mean(axis=0) for g in groups]).reshape(-1, 3)
    radii = [np.linalg.norm(g - c, axis=1).max() for g, c in zip(groups, centers, strict=True)]
    model = PointsModel(
        np.array(joints, dtype=np.int64),
        local_a,
        np.ascontiguousarray(direction, dtype=np.float64).reshape(-1, 3),
        np.array(starts, dtype=np.int64),
        np.ascontiguousarray(centers),
        np.array(radii),
    )
    _read_only(*model)
    return ClearancePoints(tuple(names), model)


class ClearanceBoxes(NamedTuple):
    """The collision boxes of some links, each in the frame of the arm joint that carries it
    (for the exact test against an object, :func:`box_overlaps_prism`); the kernels take them
    whole.

    Attributes:
        joint: (b,) index in the 7-joint chain of the joint whose frame holds the box.
        rotation: (b, 3, 3) the box's axes in that frame.
        center: (b, 3) its centre in that frame at hand opening 0 [m].
        hand_direction: (b, 3) its displacement per metre of hand opening [m/m].
        half: (b, 3) its half-extents [m].
    """

    joint: np.ndarray
    rotation: np.ndarray
    center: np.ndarray
    hand_direction: np.ndarray
    half: np.ndarray

    @classmethod
    def from_urdf(cls, links: tuple[str, ...]) -> ClearanceBoxes:
        """The collision boxes of ``links``, as the URDF has them (no ``link_margins``: a
        grown thumb box tested exactly against the cube faulted an audit stream,
        pick-and-place random-13 at 1.25x). Read once per process and ``links``; read-only."""
        return _boxes_from_urdf(tuple(links))


@functools.lru_cache(maxsize=16)
def _boxes_from_urdf(links: tuple[str, ...]) -> ClearanceBoxes:
    path = urdf_path()
    model = pin.buildModelFromUrdf(str(path))
    shapes = _collision_shapes(path)
    boxes = _collision_boxes(path)
    joints: list[int] = []
    rotations, centers, directions, halves = [], [], [], []
    for link in links:
        joint, to_joint, d = _mount(model, path, link, shapes)
        for origin, half in boxes.get(link, []):
            placement = to_joint * origin
            joints.append(joint)
            rotations.append(placement.rotation)
            centers.append(placement.translation)
            directions.append(d)
            halves.append(half)
    out = ClearanceBoxes(
        joint=np.array(joints, dtype=np.int64),
        rotation=_float_rows(rotations, (3, 3)),
        center=_float_rows(centers, (3,)),
        hand_direction=_float_rows(directions, (3,)),
        half=_float_rows(halves, (3,)),
    )
    _read_only(*out)
    return out


def _float_rows(rows: list[np.ndarray], shape: tuple[int, ...]) -> np.ndarray:
    """``rows`` stacked into a C-contiguous float64 array (len(rows), *shape)."""
    return np.ascontiguousarray(np.reshape(np.array(rows, dtype=np.float64), (-1, *shape)))


def _mount(
    model: pin.Model, path: object, link: str, shapes: Mapping[str, object]
) -> tuple[int, pin.SE3, np.ndarray]:
    """Where ``link`` sits: (index of the arm joint whose frame carries it, its placement in
    that frame at hand opening 0, its displacement per metre of hand opening in that frame)."""
    if not model.existFrame(link) or link not in shapes:
        valid = ", ".join(sorted(shapes))
        raise ValueError(f"clearance.links: {link!r} has no collision shape; valid: {valid}")
    hand_id = model.getJointId(HAND_JOINT)
    frame = model.frames[model.getFrameId(link)]
    parent = frame.parentJoint
    to_joint = frame.placement
    d = np.zeros(3)
    if parent == hand_id:
        hand_placement = model.jointPlacements[hand_id]
        d = hand_placement.rotation @ _hand_axis(path)
        to_joint = hand_placement * frame.placement
        parent = model.parents[hand_id]
    name = model.names[parent]
    if name not in ARM_JOINTS:
        raise ValueError(f"clearance.links: {link!r} is not carried by an arm joint")
    return ARM_JOINTS.index(name), to_joint, d


def _hand_axis(path: object) -> np.ndarray:
    root = ET.parse(str(path)).getroot()
    for joint in root.iter("joint"):
        if joint.get("name") == HAND_JOINT:
            axis = joint.find("axis")
            return _floats(axis.get("xyz") if axis is not None else None, "1 0 0")
    raise ValueError(f"{path}: no joint {HAND_JOINT!r}")


def _floats(text: str | None, default: str) -> np.ndarray:
    return np.array([float(x) for x in (text or default).split()])


def _collision_shapes(
    path: object,
    surface_links: frozenset[str] = frozenset(),
    margins: Mapping[str, float] | None = None,
) -> dict[str, list[tuple[pin.SE3, list[np.ndarray]]]]:
    """Per link: (placement of the shape in the link frame, its sample points in the shape's
    frame) for every ``<collision>`` box and cylinder of the URDF: a box's corners, or for a
    link of ``surface_links`` a grid on its faces; the shapes of a link in ``margins`` grown
    by that much on every side [m]."""
    root = ET.parse(str(path)).getroot()
    shapes: dict[str, list[tuple[pin.SE3, list[np.ndarray]]]] = {}
    for link in root.iter("link"):
        grow = (margins or {}).get(link.get("name", ""), 0.0)
        for col in link.iter("collision"):
            o = col.find("origin")
            xyz = _floats(o.get("xyz") if o is not None else None, "0 0 0")
            rpy = _floats(o.get("rpy") if o is not None else None, "0 0 0")
            placement = pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)
            geometry = col.find("geometry")
            if geometry is None:
                continue
            box, cyl = geometry.find("box"), geometry.find("cylinder")
            if box is not None:
                half = _floats(box.get("size"), "0 0 0") / 2 + grow
                if link.get("name", "") in surface_links:
                    pts = _box_surface(half)
                else:
                    pts = [np.array(s) * half for s in itertools.product((-1.0, 1.0), repeat=3)]
            elif cyl is not None:
                r = float(cyl.get("radius", 0)) + grow
                h = float(cyl.get("length", 0)) / 2 + grow
                pts = [
                    np.array([r * math.cos(a), r * math.sin(a), z])
                    for z in (-h, h)
                    for a in np.linspace(0.0, 2 * math.pi, RIM_POINTS, endpoint=False)
                ]
            else:
                continue
            shapes.setdefault(link.get("name", ""), []).append((placement, pts))
    return shapes


def _collision_boxes(path: object) -> dict[str, list[tuple[pin.SE3, np.ndarray]]]:
    """Per link: (placement in the link frame, half-extents) of every ``<collision>`` box."""
    root = ET.parse(str(path)).getroot()
    boxes: dict[str, list[tuple[pin.SE3, np.ndarray]]] = {}
    for link in root.iter("link"):
        for col in link.iter("collision"):
            box = col.find("geometry/box")
            if box is None:
                continue
            o = col.find("origin")
            xyz = _floats(o.get("xyz") if o is not None else None, "0 0 0")
            rpy = _floats(o.get("rpy") if o is not None else None, "0 0 0")
            boxes.setdefault(link.get("name", ""), []).append(
                (pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz), _floats(box.get("size"), "0 0 0") / 2)
            )
    return boxes


def _box_surface(half: np.ndarray) -> list[np.ndarray]:
    """Points on the faces of a box of half-extents ``half``, at most :data:`SURFACE_SPACING`
    apart along each axis, corners included."""
    axes = [np.linspace(-h, h, max(2, math.ceil(2 * h / SURFACE_SPACING - 1e-9) + 1)) for h in half]
    return [
        np.array(x)
        for x in itertools.product(*axes)
        if any(abs(abs(x[i]) - half[i]) < 1e-12 for i in range(3))
    ]


class PointBuffers(NamedTuple):
    """:func:`point_heights`' output for m points on n joints.

    Attributes:
        h: (m,) each point's height [m].
        xy: (m, 2) its (x, y) [m].
        Jz: (m, n) d height / d q [m/rad] (where asked for).
    """

    h: np.ndarray
    xy: np.ndarray
    Jz: np.ndarray


def point_buffers(m: int, n: int) -> PointBuffers:
    """Empty :class:`PointBuffers` for ``m`` points on ``n`` joints."""
    return PointBuffers(np.empty(m), np.empty((m, 2)), np.empty((m, n)))


class Keepout(NamedTuple):
    """One command's clearance floors (:meth:`Clearance.keepout`): the object packed for the
    kernels (:data:`NO_BOX` for none) and, per point and per box of the object links, whether
    it keeps off the object."""

    box: np.ndarray
    above: np.ndarray
    boxes_above: np.ndarray


class ObjectModel(NamedTuple):
    """An :class:`ObjectBox` as :func:`start_floors` takes it (:meth:`Clearance.object_args`).

    Attributes:
        present: whether there is an object to keep off.
        center: (3,) its centre [m]; yaw: its rotation about the vertical [rad];
        half: (3,) its half-extents [m] (zeros where there is none).
    """

    present: bool
    center: np.ndarray
    yaw: float
    half: np.ndarray


class ClearanceModel(NamedTuple):
    """A :class:`Clearance`'s points on the chain and its floors' and QP's settings, as its
    kernels take them.

    Attributes:
        chain: the IK's chain.
        points: every point (the corners and rims, and the object links' surface grids).
        floor: the table's floor, ``table_height + min_height`` [m].
        object_min_height, tolerance, band, max_iterations: the ``[clearance]`` settings of
            the same names.
        regularization: (n, n) ``regularization`` times the identity.
    """

    chain: Chain
    points: PointsModel
    floor: float
    object_min_height: float
    tolerance: float
    band: float
    max_iterations: int
    regularization: np.ndarray


class KeepoutModel(NamedTuple):
    """What keeps off an object from above (:func:`start_floors`).

    Attributes:
        object_points: (m,) the points that may (those of ``object_links``).
        boxes: the collision boxes of ``object_links``.
        table_height, object_resting_height, object_margin: the ``[clearance]`` settings of
            the same names.
        no_object: the floors without an object (the table's alone).
    """

    object_points: np.ndarray
    boxes: ClearanceBoxes
    table_height: float
    object_resting_height: float
    object_margin: float
    no_object: Keepout


class Workspace(NamedTuple):
    """A :class:`Clearance`'s work buffers, for m points and b object boxes.

    Attributes:
        points: the points' heights, (x, y) and height Jacobian (:func:`point_heights`).
        floors: (m,) each point's floor [m].
        over: (m,) whether each point is over the object's footprint.
        box_lowest: (b,) each box's lowest height [m]; box_over: (b,) whether it reaches over
            the object's footprint.
    """

    points: PointBuffers
    floors: np.ndarray
    over: np.ndarray
    box_lowest: np.ndarray
    box_over: np.ndarray


@njit(cache=True)
def point_heights(
    chain: Chain,
    q: np.ndarray,
    hand: float,
    points: PointsModel,
    out: PointBuffers,
    with_jacobian: bool,
) -> None:
    """Heights of the points (into ``out.h``), their (x, y) (``out.xy``, m x 2) and, optionally,
    d height / d q (``out.Jz``, m x n) for arm joints ``q`` [rad] and hand opening ``hand``
    [m]."""
    joint, local, hand_direction = points.joint, points.local, points.hand_direction
    h_out, xy_out, Jz_out = out.h, out.xy, out.Jz
    n = q.size
    frames = joint_frames(chain, q)
    origins, axes_w, frames_R, frames_p = frames.origins, frames.axes, frames.R, frames.p
    x = np.empty(3)
    for k in range(joint.size):
        j = joint[k]
        for r in range(3):
            x[r] = frames_p[j, r]
            for c in range(3):
                x[r] += frames_R[j, r, c] * (local[k, c] + hand * hand_direction[k, c])
        h_out[k] = x[2]
        xy_out[k, 0] = x[0]
        xy_out[k, 1] = x[1]
        if with_jacobian:
            for i in range(n):
                if i <= j:
                    z = axes_w[i]
                    Jz_out[k, i] = z[0] * (x[1] - origins[i, 1]) - z[1] * (x[0] - origins[i, 0])
                else:
                    Jz_out[k, i] = 0.0


@njit(cache=True)
def _least_squares(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """argmin |A z - b| for a tall A of independent columns, by the normal equations and a
    small Cholesky (the passive sets of :func:`_nnls` have at most a handful of columns);
    LAPACK's least squares if A'A is not numerically positive definite."""
    p = A.shape[1]
    M = A.T @ A
    y = A.T @ b
    L = np.zeros((p, p))
    for j in range(p):
        d = M[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if d <= 1e-12 * (1.0 + M[j, j]):
            return np.linalg.lstsq(A, b)[0]
        L[j, j] = math.sqrt(d)
        for i in range(j + 1, p):
            t = M[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / L[j, j]
    z = np.empty(p)
    for i in range(p):  # L w = y
        t = y[i]
        for k in range(i):
            t -= L[i, k] * z[k]
        z[i] = t / L[i, i]
    for i in range(p - 1, -1, -1):  # L' z = w
        t = z[i]
        for k in range(i + 1, p):
            t -= L[k, i] * z[k]
        z[i] = t / L[i, i]
    return z


@njit(cache=True)
def _nnls(E: np.ndarray, f: np.ndarray, max_iterations: int) -> tuple[np.ndarray, bool]:
    """Lawson-Hanson non-negative least squares: argmin |E u - f| over u >= 0."""
    m = E.shape[1]
    u = np.zeros(m)
    passive = np.zeros(m, dtype=np.bool_)
    scale = 1.0 + np.abs(E).max()
    tol = 1e-12 * scale * scale
    iterations = 0
    while True:
        w = E.T @ (f - E @ u)
        j, best = -1, tol
        for i in range(m):
            if not passive[i] and w[i] > best:
                j, best = i, w[i]
        if j < 0:
            return u, True
        passive[j] = True
        while True:
            iterations += 1
            if iterations > max_iterations:
                return u, False
            idx = np.nonzero(passive)[0]
            z = _least_squares(E[:, idx], f)
            if z.min() > 0.0:
                u[:] = 0.0
                u[idx] = z
                break
            alpha = 1.0
            for k in range(idx.size):
                if z[k] <= 0.0:
                    ui = u[idx[k]]
                    alpha = min(alpha, ui / (ui - z[k]))
            for k in range(idx.size):
                i = idx[k]
                u[i] += alpha * (z[k] - u[i])
                if u[i] <= 1e-15:
                    u[i] = 0.0
                    passive[i] = False


@njit(cache=True)
def solve_qp(
    H: np.ndarray, g: np.ndarray, A: np.ndarray, b: np.ndarray, max_iterations: int = 100
) -> tuple[np.ndarray, bool]:
    """min 1/2 x'Hx + g'x  s.t.  A x >= b, for a small symmetric positive definite H.

    Exact, as a least-distance program solved by non-negative least squares (Lawson and
    Hanson, *Solving Least Squares Problems*, ch. 23): with H = L L' and z = L'x + L^-1 g the
    problem is min |z| s.t. (A L^-T) z >= b - A x0, x0 = -H^-1 g. Returns (x, ok); ``ok`` is
    false for an infeasible problem, an iteration cap reached (``x`` is then x0) or an answer
    that misses a constraint by more than 1e-7 (1 + max |b|) (round-off, for a badly
    conditioned H with a large x0).
    """
    n = g.size
    L = np.linalg.cholesky(H)
    Linv = np.linalg.inv(L)
    x0 = -(Linv.T @ (Linv @ g))
    G = A @ Linv.T
    h = b - A @ x0
    E = np.empty((n + 1, b.size))
    E[:n] = G.T
    E[n] = h
    f = np.zeros(n + 1)
    f[n] = 1.0
    u, ok = _nnls(E, f, max_iterations)
    r = E @ u - f
    if not ok or abs(r[n]) < 1e-12:
        return x0, False
    x = x0 + Linv.T @ (-r[:n] / r[n])
    miss = (b - A @ x).max() if b.size else 0.0
    return x, bool(miss <= 1e-7 * (1.0 + np.abs(b).max()))


#: no object: the packed box of :func:`point_floors` (a negative half-extent)
NO_BOX = np.array([0.0, 0.0, 1.0, 0.0, -1.0, -1.0, 0.0])
#: no object: the centre and half-extents :meth:`Clearance.object_args` passes for it
_NO_CENTER = np.zeros(3)


@njit(cache=True)
def point_floors(
    xy: np.ndarray,
    above: np.ndarray,
    table_floor: float,
    box: np.ndarray,
    object_offset: float,
    out: np.ndarray,
) -> None:
    """Each point's floor [m] into ``out``: ``table_floor``, or, for a point flagged
    ``above`` whose (x, y) is over the object's footprint, the object's top plus
    ``object_offset`` if that is higher. ``box``: (centre x, centre y, cos yaw, sin yaw,
    half-extent u, half-extent v (footprint margin included), the object's top z);
    a negative half-extent is no object."""
    cx, cy, c, s, hu, hv, top = box[0], box[1], box[2], box[3], box[4], box[5], box[6]
    for k in range(out.size):
        f = table_floor
        if above[k] and hu >= 0.0:
            dx, dy = xy[k, 0] - cx, xy[k, 1] - cy
            if abs(c * dx + s * dy) <= hu and abs(c * dy - s * dx) <= hv:
                f = max(f, top + object_offset)
        out[k] = f


@njit(cache=True)
def _qp_rows(
    h: np.ndarray,
    Jz: np.ndarray,
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    floors: np.ndarray,
    tolerance: float,
    band: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The constraint rows A dq >= b of one clearance QP at ``q`` (heights ``h``, their
    Jacobian ``Jz``, each point's floor ``floors``)."""
    n, m = q.size, h.size
    # rows: the points near their floor, and the bounds of the joints near one (the step is
    # small; every row costs the solver, and the answer is clipped into the bounds anyway)
    k = 0
    for i in range(m):
        if h[i] < floors[i] + band:
            k += 1
    for j in range(n):
        k += (q[j] - lower[j] < BOUND_BAND) + (upper[j] - q[j] < BOUND_BAND)
    A = np.zeros((k, n))
    b = np.empty(k)
    r = 0
    for i in range(m):
        if h[i] < floors[i] + band:
            A[r] = Jz[i]
            # aim slightly above the floor: the linearization undershoots on a curved path
            b[r] = floors[i] + 0.5 * tolerance - h[i]
            r += 1
    for j in range(n):
        if q[j] - lower[j] < BOUND_BAND:
            A[r, j] = 1.0
            b[r] = lower[j] - q[j]
            r += 1
        if upper[j] - q[j] < BOUND_BAND:
            A[r, j] = -1.0
            b[r] = q[j] - upper[j]
            r += 1
    return A, b


@njit(cache=True)
def _deepest(h: np.ndarray, floors: np.ndarray) -> float:
    """max over the points of (floor - height) [m]: > 0 when a point is below its floor."""
    worst = -np.inf
    for k in range(h.size):
        worst = max(worst, floors[k] - h[k])
    return worst


@njit(cache=True)
def project_clear(
    model: ClearanceModel,
    q0: np.ndarray,
    hand: float,
    J: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    keepout: Keepout,
) -> tuple[np.ndarray, bool]:
    """:meth:`Clearance.project`: the QP step, re-linearized up to ``model.max_iterations``
    times, against ``keepout``'s floors. Returns (q, clear)."""
    chain, points = model.chain, model.points
    floor, above, box = model.floor, keepout.above, keepout.box
    object_offset, tolerance, band = model.object_min_height, model.tolerance, model.band
    n, m = q0.size, points.joint.size
    h = np.empty(m)
    xy = np.empty((m, 2))
    floors = np.empty(m)
    Jz = np.empty((m, n))
    out = PointBuffers(h, xy, Jz)
    q = q0.copy()
    g = np.zeros(n)
    H = J.T @ J + model.regularization
    for _ in range(model.max_iterations):
        point_heights(chain, q, hand, points, out, True)
        point_floors(xy, above, floor, box, object_offset, floors)
        if _deepest(h, floors) <= tolerance:
            return q, True
        A, b = _qp_rows(h, Jz, q, lower, upper, floors, tolerance, band)
        dq, _ = solve_qp(H, g, A, b)
        for j in range(n):
            q[j] = min(max(q[j] + dq[j], lower[j]), upper[j])
    point_heights(chain, q, hand, points, out, False)
    point_floors(xy, above, floor, box, object_offset, floors)
    return q, _deepest(h, floors) <= tolerance


class PathCheck(NamedTuple):
    """What :func:`configuration_clear` checks a configuration against
    (:meth:`Clearance.path_args`).

    Attributes:
        chain: the IK's chain.
        corners: the points held above ``floor`` (the corners and rims).
        floor: the floor no corner may be below [m].
        box: the object, packed as in :func:`point_floors` (:data:`NO_BOX` for none).
        tolerance: how far below the object's top a box may reach [m].
        boxes: the object links' collision boxes; boxes_above: (b,) those kept off the object.
    """

    chain: Chain
    corners: PointsModel
    floor: float
    box: np.ndarray
    tolerance: float
    boxes: ClearanceBoxes
    boxes_above: np.ndarray


class PathBuffers(NamedTuple):
    """The work buffers of :func:`configuration_clear` for n arm joints.

    Attributes:
        q: (n,) the arm joints. frames: the joints' frames (:func:`joint_frames_into`).
        Ra: (3, 3) a box's axes and ca: (3,) its centre (:func:`_box_world`); Ra also the
            scratch of :func:`joint_heights_into`.
        sat: (4, 3, 3) the scratch of the separating-axis test.
        rows: (n, 3) the frames' third rows; heights: (n,) their origins' heights [m].
    """

    q: np.ndarray
    frames: JointFrames
    Ra: np.ndarray
    ca: np.ndarray
    sat: np.ndarray
    rows: np.ndarray
    heights: np.ndarray


@njit(cache=True)
def path_buffers(n: int) -> PathBuffers:
    """The work buffers of :func:`configuration_clear` for ``n`` arm joints (allocated once
    per check, none per sample)."""
    return PathBuffers(
        np.empty(n), frame_buffers(n), np.empty((3, 3)), np.empty(3), np.empty((4, 3, 3)),
        np.empty((n, 3)), np.empty(n),
    )  # fmt: skip


#: how far a bound of :func:`configuration_clear` must clear its floor to stand for the exact
#: test [m]: far above the rounding of either (1e-15 m at a metre), so the decisions are the
#: exact test's bit for bit
BOUND_MARGIN = 1e-9


@njit(cache=True)
def configuration_clear(position: np.ndarray, check: PathCheck, buffers: PathBuffers) -> bool:
    """Whether at ``position`` (8: the arm joints, the hand last) no corner of ``check`` is
    below its ``floor`` (the corners and rims: a box's lowest point is a corner) and no box
    flagged in ``check.boxes_above`` reaches into the prism under the object's top less
    ``check.tolerance`` (exact, where points could miss an edge that crosses the object).
    ``buffers``: :func:`path_buffers`.

    Bounds first, the same answers: a shape whose points' sphere (``group_center``,
    ``group_radius``) clears the floor by :data:`BOUND_MARGIN` has every point above it, and a
    flagged box whose lowest corner (from the frames' heights alone) is that far above the
    object's top is separated from the prism along the vertical, one of the exact test's
    axes; only the rest is tested point by point and box by box."""
    chain, corners, boxes = check.chain, check.corners, check.boxes
    joint, local, hand_direction = corners.joint, corners.local, corners.hand_direction
    group_start, group_center = corners.group_start, corners.group_center
    group_radius = corners.group_radius
    floor, box, boxes_above = check.floor, check.box, check.boxes_above
    q, Ra, ca, sat = buffers.q, buffers.Ra, buffers.ca, buffers.sat
    rows, heights = buffers.rows, buffers.heights
    n = q.size
    for j in range(n):
        q[j] = position[j]
    hand = position[n]
    # the table needs the heights alone (the frames' third rows: the same numbers as the
    # whole frames' there); the whole frames only where a kept-off box may reach the object
    joint_heights_into(chain, q, rows, heights, Ra)
    bound = floor + BOUND_MARGIN
    for g in range(group_radius.size):
        first = group_start[g]
        j = joint[first]
        z = heights[j]
        for c in range(3):
            z += rows[j, c] * (group_center[g, c] + hand * hand_direction[first, c])
        if z - group_radius[g] > bound:
            continue
        for k in range(first, group_start[g + 1]):
            z = heights[j]
            for c in range(3):
                z += rows[j, c] * (local[k, c] + hand * hand_direction[k, c])
            if z < floor:
                return False
    box_joint, box_rotation, box_center = boxes.joint, boxes.rotation, boxes.center
    box_hand_direction, box_half = boxes.hand_direction, boxes.half
    top = box[6] - check.tolerance
    near = False
    for k in range(box_joint.size):
        if boxes_above[k]:
            j = box_joint[k]
            z = heights[j]
            for c in range(3):
                z += rows[j, c] * (box_center[k, c] + hand * box_hand_direction[k, c])
            for i in range(3):
                up = (rows[j, 0] * box_rotation[k, 0, i] + rows[j, 1] * box_rotation[k, 1, i]
                      + rows[j, 2] * box_rotation[k, 2, i])  # fmt: skip
                z -= abs(up) * box_half[k, i]
            if z <= top + BOUND_MARGIN:
                near = True
                break
    if not near:
        return True
    joint_frames_into(chain, q, buffers.frames)
    for k in range(box_joint.size):
        if boxes_above[k]:
            _box_world(buffers.frames, boxes, k, hand, Ra, ca)
            if _box_overlaps_prism_into(Ra, ca, box_half[k], box, top, 1.0, sat):
                return False
    return True


@njit(cache=True)
def _path_clear(positions: np.ndarray, check: PathCheck) -> bool:
    """:func:`configuration_clear` of every row of ``positions`` (k x 8, the hand last)
    against ``check`` (:meth:`Clearance.path_args`)."""
    buffers = path_buffers(positions.shape[1] - 1)
    for r in range(positions.shape[0]):
        if not configuration_clear(positions[r], check, buffers):
            return False
    return True


@njit(cache=True)
def box_overlaps_prism(
    Ra: np.ndarray, ca: np.ndarray, a: np.ndarray, box: np.ndarray, top: float, depth: float
) -> bool:
    """Whether the oriented box (axes ``Ra`` as columns, centre ``ca``, half-extents ``a``)
    overlaps the vertical prism over the object's footprint from ``top`` down by ``depth``
    (``box`` packed as in :func:`point_floors`). The separating-axis test of two oriented
    boxes (15 axes; Ericson, *Real-Time Collision Detection*, 4.4.1)."""
    return _box_overlaps_prism_into(Ra, ca, a, box, top, depth, np.empty((4, 3, 3)))


@njit(cache=True)
def _box_overlaps_prism_into(
    Ra: np.ndarray,
    ca: np.ndarray,
    a: np.ndarray,
    box: np.ndarray,
    top: float,
    depth: float,
    work: np.ndarray,
) -> bool:
    """:func:`box_overlaps_prism` with ``work`` (4, 3, 3) as scratch (no allocation)."""
    cx, cy, c, s, hu, hv = box[0], box[1], box[2], box[3], box[4], box[5]
    Rb, R, AbsR = work[0], work[1], work[2]
    b, tw, t = work[3, 0], work[3, 1], work[3, 2]
    b[0], b[1], b[2] = hu, hv, 0.5 * depth
    Rb[0, 0], Rb[0, 1], Rb[0, 2] = c, -s, 0.0
    Rb[1, 0], Rb[1, 1], Rb[1, 2] = s, c, 0.0
    Rb[2, 0], Rb[2, 1], Rb[2, 2] = 0.0, 0.0, 1.0
    tw[0], tw[1], tw[2] = cx - ca[0], cy - ca[1], top - 0.5 * depth - ca[2]
    for i in range(3):
        t[i] = Ra[0, i] * tw[0] + Ra[1, i] * tw[1] + Ra[2, i] * tw[2]
        for j in range(3):
            R[i, j] = Ra[0, i] * Rb[0, j] + Ra[1, i] * Rb[1, j] + Ra[2, i] * Rb[2, j]
            AbsR[i, j] = abs(R[i, j]) + 1e-9
    for i in range(3):
        if abs(t[i]) > a[i] + b[0] * AbsR[i, 0] + b[1] * AbsR[i, 1] + b[2] * AbsR[i, 2]:
            return False
    for j in range(3):
        tj = t[0] * R[0, j] + t[1] * R[1, j] + t[2] * R[2, j]
        if abs(tj) > a[0] * AbsR[0, j] + a[1] * AbsR[1, j] + a[2] * AbsR[2, j] + b[j]:
            return False
    for i in range(3):
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            ra = a[i1] * AbsR[i2, j] + a[i2] * AbsR[i1, j]
            rb = b[j1] * AbsR[i, j2] + b[j2] * AbsR[i, j1]
            if abs(t[i2] * R[i1, j] - t[i1] * R[i2, j]) > ra + rb:
                return False
    return True


@njit(cache=True)
def _box_world(
    frames: JointFrames,
    boxes: ClearanceBoxes,
    k: int,
    hand: float,
    Ra: np.ndarray,
    ca: np.ndarray,
) -> None:
    """Box ``k``'s axes (as columns, into ``Ra``) and centre (into ``ca``) in the base frame,
    at the joint frames ``frames``."""
    joint = boxes.joint[k]
    rotation, center, hand_direction = boxes.rotation[k], boxes.center[k], boxes.hand_direction[k]
    F = frames.R[joint]
    for r in range(3):
        ca[r] = frames.p[joint, r]
        for c in range(3):
            ca[r] += F[r, c] * (center[c] + hand * hand_direction[c])
            Ra[r, c] = (
                F[r, 0] * rotation[0, c] + F[r, 1] * rotation[1, c] + F[r, 2] * rotation[2, c]
            )


@njit(cache=True)
def box_state(
    chain: Chain,
    q: np.ndarray,
    hand: float,
    boxes: ClearanceBoxes,
    box: np.ndarray,
    lowest: np.ndarray,
    over: np.ndarray,
) -> None:
    """Per box of ``boxes`` at arm joints ``q`` and hand opening ``hand``: the height of its
    lowest point [m] (into ``lowest``) and whether it reaches over the object's footprint at
    any height (``over``; ``box`` packed as in :func:`point_floors`)."""
    half = boxes.half
    frames = joint_frames(chain, q)
    Ra, ca = np.empty((3, 3)), np.empty(3)
    for k in range(boxes.joint.size):
        _box_world(frames, boxes, k, hand, Ra, ca)
        lowest[k] = ca[2] - (
            abs(Ra[2, 0]) * half[k, 0] + abs(Ra[2, 1]) * half[k, 1] + abs(Ra[2, 2]) * half[k, 2]
        )
        over[k] = box[4] >= 0.0 and box_overlaps_prism(Ra, ca, half[k], box, 1e3, 2e3)


@njit(cache=True)
def over_footprint(xy: np.ndarray, box: np.ndarray, out: np.ndarray) -> None:
    """Whether each point's (x, y) is over the object's footprint (``box`` as in
    :func:`point_floors`)."""
    cx, cy, c, s, hu, hv = box[0], box[1], box[2], box[3], box[4], box[5]
    for k in range(out.size):
        dx, dy = xy[k, 0] - cx, xy[k, 1] - cy
        out[k] = hu >= 0.0 and abs(c * dx + s * dy) <= hu and abs(c * dy - s * dx) <= hv


@njit(cache=True)
def _keepout_floors(
    model: ClearanceModel,
    keepouts: KeepoutModel,
    work: Workspace,
    q: np.ndarray,
    hand: float,
    level: float,
    box: np.ndarray,
) -> tuple[float, np.ndarray, np.ndarray]:
    """:meth:`Clearance.keepout`'s floors for an object on the table (``box``, packed as in
    :func:`point_floors`), in one pass: the lowest point's height [m] and which points and
    boxes start at ``level`` or higher (the last command's floors aside)."""
    out = work.points
    point_heights(model.chain, q, hand, model.points, out, False)
    above = keepouts.object_points & (out.h >= level)
    box_state(model.chain, q, hand, keepouts.boxes, box, work.box_lowest, work.box_over)
    boxes_above = work.box_lowest >= level
    return out.h.min(), above, boxes_above


@njit(cache=True)
def violation_depth(
    model: ClearanceModel, work: Workspace, q: np.ndarray, hand: float, keepout: Keepout
) -> float:
    """:meth:`Clearance.violation` in one pass."""
    out = work.points
    point_heights(model.chain, q, hand, model.points, out, False)
    point_floors(out.xy, keepout.above, model.floor, keepout.box, model.object_min_height,
                 work.floors)  # fmt: skip
    return _deepest(out.h, work.floors)


@njit(cache=True)
def start_floors(  # pragma: no cover - compiled
    model: ClearanceModel,
    keepouts: KeepoutModel,
    work: Workspace,
    q: np.ndarray,
    hand: float,
    obj: ObjectModel,
    known: bool,
    last: Keepout,
) -> tuple[float, bool, Keepout]:
    """:meth:`Clearance.start` compiled: the lowest point's height at the command's start
    state (arm joints ``q``, hand opening ``hand``) and its floors.

    Args:
        obj: :meth:`Clearance.object_args`. known: ``last`` is the last command's keep-out,
            not the table's alone.

    Returns:
        (the lowest height [m], whether the object is kept off, the floors: the table's alone,
        ``keepouts.no_object``, where it is not).
    """
    center, half, margin = obj.center, obj.half, keepouts.object_margin
    hx, hy, hz = half[0], half[1], half[2]
    # (lifted more than object_resting_height: in the hand, not an obstacle)
    if obj.present and center[2] - hz <= keepouts.table_height + keepouts.object_resting_height:
        top = center[2] + hz
        box = np.array(
            [center[0], center[1], math.cos(obj.yaw), math.sin(obj.yaw), hx + margin,
             hy + margin, top]
        )  # fmt: skip
        level = top + model.object_min_height - model.tolerance
        lowest, above, boxes_above = _keepout_floors(model, keepouts, work, q, hand, level, box)
        if known:  # what kept off the object and is still over its footprint stays above
            over_footprint(work.points.xy, box, work.over)
            above |= last.above & work.over
            boxes_above |= last.boxes_above & work.box_over
        return lowest, True, Keepout(box, above, boxes_above)
    point_heights(model.chain, q, hand, model.points, work.points, False)
    return work.points.h.min(), False, keepouts.no_object


@dataclass(frozen=True)
class ObjectBox:
    """A box on the table that the hand's points keep off from above (the task's cube, where
    the robot perceives it).

    Attributes:
        center: its centre, base frame (3) [m].
        yaw: its rotation about the vertical [rad] (a tilt is not modelled).
        half_extents: half its edge lengths along its own x, y, z [m].
    """

    center: np.ndarray
    yaw: float
    half_extents: tuple[float, float, float]


#: every kernel :class:`Clearance` calls, compiled by its first instance
_KERNELS = (
    point_heights,
    solve_qp,
    start_floors,
    violation_depth,
    project_clear,
    _qp_rows,
    _path_clear,
)


class Clearance:
    """The clearance model of ``controllers/anthro_arm.toml``'s ``[clearance]`` on the IK's
    chain. One instance per command layer (it holds work buffers). ``hand_free``: the task lets
    the hand open, so ``free_hand_link_margins`` apply too (:meth:`ClearanceConfig.margins`)."""

    def __init__(self, chain: Chain, config: ClearanceConfig, hand_free: bool = False) -> None:
        self.config = config
        #: each grown link's margin [m] (this model's: ``hand_free`` decides)
        self.margins = margins = config.margins(hand_free)
        self.points = ClearancePoints.from_urdf(config.links, config.object_links, margins)
        #: the corners and rims alone: what the plan's check against the table needs (a box's
        #: lowest point is a corner; the object's boxes are tested whole)
        self.corners = (
            ClearancePoints.from_urdf(config.links, (), margins)
            if config.object_links
            else self.points
        )
        self.chain = chain
        self.floor = float(config.table_height + config.min_height)
        m, n = self.points.model.joint.size, chain.axis.shape[0]
        #: the points that keep off an object from above (those of ``object_links``)
        self.object_points = np.array(
            [link in config.object_links for link in self.points.links], dtype=np.bool_
        )
        self._keepout_on = bool(self.object_points.any())
        #: the collision boxes of ``object_links``, tested exactly against the object
        self.object_boxes = ClearanceBoxes.from_urdf(config.object_links)
        b = self.object_boxes.joint.size
        #: this instance's work buffers (the points' heights, (x, y) and height Jacobian
        #: after :meth:`heights`)
        self.work = Workspace(
            point_buffers(m, n), np.empty(m), np.empty(m, dtype=np.bool_), np.empty(b),
            np.empty(b, dtype=np.bool_),
        )  # fmt: skip
        #: the floors without an object: the table's alone
        self.no_object = Keepout(NO_BOX, np.zeros(m, dtype=np.bool_), np.zeros(b, dtype=np.bool_))
        #: the kernels' models: the points on the chain and the settings; the keep-out's
        self.model = ClearanceModel(
            chain=chain,
            points=self.points.model,
            floor=self.floor,
            object_min_height=float(config.object_min_height),
            tolerance=float(config.tolerance),
            band=float(config.band),
            max_iterations=int(config.max_iterations),
            regularization=config.regularization * np.eye(n),
        )
        self.keepouts = KeepoutModel(
            object_points=self.object_points,
            boxes=self.object_boxes,
            table_height=float(config.table_height),
            object_resting_height=float(config.object_resting_height),
            object_margin=float(config.object_margin),
            no_object=self.no_object,
        )
        # compile (or load) the kernels now, not inside a control loop (once a process: a
        # layer is built every episode)
        if not all(kernel.overloads for kernel in _KERNELS):  # (.signatures: ~5 us each)
            self._compile_kernels(n)

    def _compile_kernels(self, n: int) -> None:
        self.heights(np.zeros(n), 0.0, jacobian=True)
        solve_qp(np.eye(n), np.zeros(n), np.eye(n), np.zeros(n))
        box = ObjectBox(np.array([0.3, 0.0, 0.025]), 0.0, (0.025, 0.025, 0.025))
        keepout = self.keepout(np.zeros(n), 0.0, box)
        keepout = self.keepout(np.zeros(n), 0.0, box, keepout)
        self.violation(np.zeros(n), 0.0, keepout)
        self.project(np.zeros(n), 0.0, np.eye(6, n), -np.ones(n), np.ones(n), keepout)
        self.qp(np.zeros(n), 0.0, np.eye(n), -np.ones(n), np.ones(n))
        self.path_clear(np.zeros((1, n + 1)), 0.0, keepout)

    def heights(self, q: np.ndarray, hand: float, jacobian: bool = False) -> np.ndarray:
        """Height of every point [m] at arm joints ``q`` and hand opening ``hand`` (their
        (x, y) are in ``work.points.xy`` after the call, with ``jacobian`` their height
        Jacobian in ``work.points.Jz``)."""
        point_heights(
            self.chain, np.ascontiguousarray(q, dtype=np.float64), float(hand),
            self.points.model, self.work.points, jacobian,
        )  # fmt: skip
        return self.work.points.h

    def min_height(self, q: np.ndarray, hand: float) -> float:
        """The lowest point's height [m]."""
        return float(self.heights(q, hand).min())

    def keepout(
        self,
        q: np.ndarray,
        hand: float,
        obj: ObjectBox | None,
        previous: Keepout | None = None,
    ) -> Keepout:
        """The floors for one command that starts at arm joints ``q`` and hand opening
        ``hand`` (the commanded state), with ``previous`` the last command's.

        Every point has the table's floor. A point of :attr:`object_points` (and a box of
        :attr:`object_boxes`) keeps off ``obj`` from above if it starts at least
        ``object_min_height`` above the object's top (less the tolerance), or if it kept off
        it in ``previous`` and is still over the object's footprint (grown by
        ``object_margin``): what is above stays above while it is over the object, so a point
        stopped just over the top cannot go down into it with the next command. Such a point
        is aimed at ``object_min_height`` above the top (the QP), and refused below the top
        itself (the plan's check, exact for the boxes): the height in between is slack, so a
        palm that hovers over the cube while the pads push it is not stopped by each
        millimetre it dips. A point that starts lower, and was not over the object, is beside
        it (pads that grasp or push it) and keeps the table's floor alone. An object lifted
        more than ``object_resting_height`` off the table is in the hand and kept off by
        nothing (the table's floors alone)."""
        _, keepout = self.start(q, hand, obj, previous)
        return keepout

    def start(
        self, q: np.ndarray, hand: float, obj: ObjectBox | None, previous: Keepout | None = None
    ) -> tuple[float, Keepout]:
        """:meth:`min_height` and :meth:`keepout` of one command's start state (arm joints
        ``q``, hand opening ``hand``) from one pass of the kinematics."""
        known, last = self.previous_args(previous)
        lowest, kept_off, keepout = start_floors(
            model=self.model,
            keepouts=self.keepouts,
            work=self.work,
            q=np.ascontiguousarray(q, dtype=np.float64),
            hand=float(hand),
            obj=self.object_args(obj),
            known=known,
            last=last,
        )
        return lowest, (keepout if kept_off else self.no_object)

    def previous_args(self, previous: Keepout | None) -> tuple[bool, Keepout]:
        """The last command's keep-out as :func:`start_floors` takes it: (whether there is
        one beyond the table's, it or :attr:`no_object`)."""
        if previous is None or previous is self.no_object:
            return False, self.no_object
        return True, previous

    def object_args(self, obj: ObjectBox | None) -> ObjectModel:
        """``obj`` as :func:`start_floors` takes it (none where this model keeps off no
        object)."""
        if obj is None or not self._keepout_on:
            return ObjectModel(False, _NO_CENTER, 0.0, _NO_CENTER)
        center = np.array(obj.center, dtype=np.float64)  # (writable: one compiled type)
        return ObjectModel(
            True, center, float(obj.yaw), np.asarray(obj.half_extents, dtype=np.float64)
        )

    def violation(self, q: np.ndarray, hand: float, keepout: Keepout) -> float:
        """How far the deepest point is below the height it is aimed at, at ``q``, ``hand``
        [m] (<= 0: clear; over the object that is ``object_min_height`` above its top)."""
        deepest = violation_depth(
            self.model, self.work, np.ascontiguousarray(q, dtype=np.float64), float(hand),
            keepout,
        )  # fmt: skip
        return float(deepest)

    def project(
        self,
        q: np.ndarray,
        hand: float,
        task_jacobian: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        keepout: Keepout | None = None,
    ) -> tuple[np.ndarray, bool]:
        """``q`` moved the least (in the weighted hand-task metric) to clear its floors.

        Args:
            q: the IK's answer (7 arm joints) [rad]. hand: the hand opening it goes with [m].
            task_jacobian: the weighted 6 x 7 hand-task Jacobian at ``q``.
            lower, upper: the joint target bounds (7) [rad].
            keepout: the floors (:meth:`keepout`; default: the table's alone).

        Returns:
            (q', clear): ``q'`` within the bounds; ``clear`` when every point is at or above
            its floor (within ``clearance.tolerance``). ``q`` itself when it is clear already.
        """
        f64 = np.float64
        q_out, ok = project_clear(
            self.model, np.ascontiguousarray(q, dtype=f64), float(hand),
            np.ascontiguousarray(task_jacobian, dtype=f64), np.ascontiguousarray(lower, dtype=f64),
            np.ascontiguousarray(upper, dtype=f64), self.no_object if keepout is None else keepout,
        )  # fmt: skip
        return q_out, bool(ok)

    def qp(
        self, q: np.ndarray, hand: float, H: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The first QP's constraint rows (A, b) that :meth:`project` solves at ``q`` against
        the table (for benchmarks and tests)."""
        h = self.heights(q, hand, jacobian=True)
        floors = self.work.floors
        floors[:] = self.floor
        return _qp_rows(
            h, self.work.points.Jz, np.ascontiguousarray(q, dtype=np.float64), lower, upper,
            floors, self.config.tolerance, self.config.band,
        )  # fmt: skip

    def path_clear(
        self, positions: np.ndarray, start_height: float, keepout: Keepout | None = None
    ) -> bool:
        """Whether every configuration of ``positions`` (k x 8, the hand last) is clear of its
        floors (``keepout``; default: the table's alone). A path that starts below the table's
        floor (after contact) counts as clear there while it goes no lower than
        ``start_height``, the start's lowest point [m]."""
        positions = np.ascontiguousarray(positions, dtype=np.float64)
        return bool(_path_clear(positions, self.path_args(start_height, keepout)))

    def path_args(self, start_height: float, keepout: Keepout | None = None) -> PathCheck:
        """What :func:`configuration_clear` checks :meth:`path_clear`'s configurations
        against, for a plan whose start's lowest point is at ``start_height`` [m] (for callers
        that check plans themselves): the corners above the table's floor, less the tolerance
        (a plan that starts below it, after contact, is held to no lower than its start), and
        the boxes that keep off the object (``keepout``; default: none)."""
        k = self.no_object if keepout is None else keepout
        tolerance = float(self.config.tolerance)
        return PathCheck(
            chain=self.chain,
            corners=self.corners.model,
            floor=min(self.floor - tolerance, float(start_height)),
            box=k.box,
            tolerance=tolerance,
            boxes=self.object_boxes,
            boxes_above=k.boxes_above,
        )
