"""The arm's clearance points and boxes: read from the URDF's collision shapes, placed at a
configuration.

The points (:class:`ClearancePoints`) are the corners of the collision boxes (a mesh: the box
of its vertices) and the end rims of the collision cylinders of some links (of the links that
keep off an object, the boxes' whole surfaces), each in the frame of the arm joint that carries
it; the points of a gripper joint's child link (the anthro hand's thumb pad, a mimic pair's
fingers) move with the gripper coordinate. The boxes
(:class:`ClearanceBoxes`) are those links' collision boxes whole, for the exact test against
an object (:mod:`anthro_stack.control.clearance_path`). :func:`point_heights` and
:func:`box_world` place them on the IK's chain (:mod:`anthro_stack.control.chain`) at given
arm joints and hand opening. :class:`anthro_stack.control.clearance.Clearance` builds on them.

Units: m, rad; heights in the base frame.
"""

from __future__ import annotations

import functools
import itertools
import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numba import njit

from anthro_stack.control.chain import Chain, JointFrames, joint_frames
from anthro_stack.robot import RobotSpec, mesh_path

#: points around a collision cylinder's rim, at each end
RIM_POINTS = 8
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
            them: a cheap lower bound of their heights,
            :func:`~anthro_stack.control.clearance_path.configuration_clear`).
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
        robot: RobotSpec,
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
            robot, tuple(links), tuple(surface_links), tuple(sorted((margins or {}).items()))
        )


def _read_only(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


@functools.lru_cache(maxsize=16)
def _points_from_urdf(
    robot: RobotSpec,
    links: tuple[str, ...],
    surface_links: tuple[str, ...],
    margins: tuple[tuple[str, float], ...],
) -> ClearancePoints:
    path = robot.urdf_path
    model = pin.buildModelFromUrdf(str(path))
    shapes = _collision_shapes(path, frozenset(surface_links), dict(margins))
    names, joints, local, direction, starts = [], [], [], [], [0]
    for link in links:
        joint, to_joint, d = _mount(model, robot, link, shapes)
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
    (for the exact test against an object,
    :func:`~anthro_stack.control.clearance_path.box_overlaps_prism`); the kernels take them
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
    def from_urdf(cls, robot: RobotSpec, links: tuple[str, ...]) -> ClearanceBoxes:
        """The collision boxes of ``links``, as the URDF has them (no ``link_margins``: a
        grown thumb box tested exactly against the cube faulted an audit stream,
        pick-and-place random-13 at 1.25x). Read once per process and ``links``; read-only."""
        return _boxes_from_urdf(robot, tuple(links))


@functools.lru_cache(maxsize=16)
def _boxes_from_urdf(robot: RobotSpec, links: tuple[str, ...]) -> ClearanceBoxes:
    path = robot.urdf_path
    model = pin.buildModelFromUrdf(str(path))
    shapes = _collision_shapes(path)
    boxes = _collision_boxes(path)
    joints: list[int] = []
    rotations, centers, directions, halves = [], [], [], []
    for link in links:
        joint, to_joint, d = _mount(model, robot, link, shapes)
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
    model: pin.Model, robot: RobotSpec, link: str, shapes: Mapping[str, object]
) -> tuple[int, pin.SE3, np.ndarray]:
    """Where ``link`` sits: (index of the arm joint whose frame carries it, its placement in
    that frame at gripper coordinate 0, its displacement per unit of the gripper coordinate in
    that frame: a gripper joint's axis, times its mimic multiplier for a mimic)."""
    if not model.existFrame(link) or link not in shapes:
        valid = ", ".join(sorted(shapes))
        raise ValueError(f"clearance.links: {link!r} has no collision shape; valid: {valid}")
    frame = model.frames[model.getFrameId(link)]
    parent = frame.parentJoint
    to_joint = frame.placement
    d = np.zeros(3)
    gripper = _gripper_axes(robot)
    if model.names[parent] in gripper:
        placement = model.jointPlacements[parent]
        d = placement.rotation @ gripper[model.names[parent]]
        to_joint = placement * frame.placement
        parent = model.parents[parent]
    name = model.names[parent]
    if name not in robot.arm_joints:
        raise ValueError(f"clearance.links: {link!r} is not carried by an arm joint")
    return robot.arm_joints.index(name), to_joint, d


def _gripper_axes(robot: RobotSpec) -> dict[str, np.ndarray]:
    """Each gripper joint's motion per unit of the gripper coordinate, in its own frame: its
    axis, a mimic's times its ``<mimic multiplier>`` (default 1)."""
    root = ET.parse(str(robot.urdf_path)).getroot()
    out = {}
    for joint in root.iter("joint"):
        name = joint.get("name", "")
        if name not in robot.gripper.joints:
            continue
        axis = joint.find("axis")
        mimic = joint.find("mimic")
        factor = float(mimic.get("multiplier", "1")) if mimic is not None else 1.0
        out[name] = factor * _floats(axis.get("xyz") if axis is not None else None, "1 0 0")
    return out


def _floats(text: str | None, default: str) -> np.ndarray:
    return np.array([float(x) for x in (text or default).split()])


def _mesh_file(name: str, urdf: Path) -> Path:
    """A URDF mesh file (:func:`~anthro_stack.robot.mesh_path`), which must exist."""
    path = mesh_path(name, urdf)
    if not path.is_file():
        raise ValueError(f"{urdf}: collision mesh {name!r} not found at {path}")
    return path


@functools.lru_cache(maxsize=64)
def _mesh_bounds(path: Path, scale: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper corner of a mesh's axis-aligned bounds in its own frame [m]."""
    import trimesh

    mesh = trimesh.load(str(path), force="mesh")
    lo, hi = (np.asarray(b, dtype=np.float64) * np.asarray(scale) for b in mesh.bounds)
    return np.minimum(lo, hi), np.maximum(lo, hi)


def _urdf_shapes(path: Path) -> dict[str, list[tuple[str, pin.SE3, np.ndarray]]]:
    """Per link, its ``<collision>`` shapes: ("box", placement in the link frame,
    half-extents) for a box, and for a mesh its bounding box in its own frame (the points and
    the object test use that box: a mesh is kept clear by the box around it); ("cylinder",
    placement, (radius, half-length)) for a cylinder. Spheres and shapes without geometry are
    left out."""
    root = ET.parse(str(path)).getroot()
    out: dict[str, list[tuple[str, pin.SE3, np.ndarray]]] = {}
    for link in root.iter("link"):
        for col in link.iter("collision"):
            o = col.find("origin")
            xyz = _floats(o.get("xyz") if o is not None else None, "0 0 0")
            rpy = _floats(o.get("rpy") if o is not None else None, "0 0 0")
            placement = pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)
            geometry = col.find("geometry")
            if geometry is None:
                continue
            box, cyl, mesh = geometry.find("box"), geometry.find("cylinder"), geometry.find("mesh")
            if box is not None:
                shape = ("box", placement, _floats(box.get("size"), "0 0 0") / 2)
            elif cyl is not None:
                size = np.array([float(cyl.get("radius", 0)), float(cyl.get("length", 0)) / 2])
                shape = ("cylinder", placement, size)
            elif mesh is not None:
                scale = tuple(_floats(mesh.get("scale"), "1 1 1"))
                lo, hi = _mesh_bounds(_mesh_file(mesh.get("filename", ""), path), scale)
                centre = pin.SE3(np.eye(3), (lo + hi) / 2)
                shape = ("box", placement * centre, (hi - lo) / 2)
            else:
                continue
            out.setdefault(link.get("name", ""), []).append(shape)
    return out


def _collision_shapes(
    path: Path,
    surface_links: frozenset[str] = frozenset(),
    margins: Mapping[str, float] | None = None,
) -> dict[str, list[tuple[pin.SE3, list[np.ndarray]]]]:
    """Per link: (placement of the shape in the link frame, its sample points in the shape's
    frame) for every collision shape of the URDF (:func:`_urdf_shapes`): a box's corners, or
    for a link of ``surface_links`` a grid on its faces, a cylinder's end rims; the shapes of a
    link in ``margins`` grown by that much on every side [m]."""
    shapes: dict[str, list[tuple[pin.SE3, list[np.ndarray]]]] = {}
    for link, found in _urdf_shapes(path).items():
        grow = (margins or {}).get(link, 0.0)
        for kind, placement, size in found:
            if kind == "box":
                half = size + grow
                if link in surface_links:
                    pts = _box_surface(half)
                else:
                    pts = [np.array(s) * half for s in itertools.product((-1.0, 1.0), repeat=3)]
            else:
                r, h = size[0] + grow, size[1] + grow
                pts = [
                    np.array([r * math.cos(a), r * math.sin(a), z])
                    for z in (-h, h)
                    for a in np.linspace(0.0, 2 * math.pi, RIM_POINTS, endpoint=False)
                ]
            shapes.setdefault(link, []).append((placement, pts))
    return shapes


def _collision_boxes(path: Path) -> dict[str, list[tuple[pin.SE3, np.ndarray]]]:
    """Per link: (placement in the link frame, half-extents) of every collision box (a mesh's
    bounding box included, :func:`_urdf_shapes`)."""
    return {
        link: [(placement, size) for kind, placement, size in found if kind == "box"]
        for link, found in _urdf_shapes(path).items()
    }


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
def box_world(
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
