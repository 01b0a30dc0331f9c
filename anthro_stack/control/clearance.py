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

The points are the corners of the collision boxes (a mesh: its box) and rims of the collision
cylinders of the configured links, read from the URDF (the one model every backend loads;
:mod:`anthro_stack.control.clearance_points`). The links a gripper joint carries (the anthro
hand's thumb pad, a mimic pair's fingers) move with the gripper coordinate. Heights and
Jacobians come from compiled kernels on the IK's chain (:mod:`anthro_stack.control.chain`),
checked against Pinocchio in the tests; the QP is solved exactly as a least-distance program
(compiled Lawson-Hanson NNLS on the arm's joints,
:mod:`anthro_stack.control.clearance_qp`), checked against OSQP in the tests; at this size it
is faster than a call through OSQP's Python interface (``anthro-stack bench ik`` times both).
The plan's check and the exact test of the hand's boxes against an object are
:mod:`anthro_stack.control.clearance_path`'s. This module holds the floors (the table's, and
an object's kept off from above) and :class:`Clearance`, which runs them all.

Units: m, rad; heights in the base frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numba import njit

from anthro_stack.config import ClearanceConfig
from anthro_stack.control.chain import Chain
from anthro_stack.control.clearance_path import PathCheck, box_state, positions_clear
from anthro_stack.control.clearance_points import (
    ClearanceBoxes,
    ClearancePoints,
    PointBuffers,
    PointsModel,
    point_buffers,
    point_heights,
)
from anthro_stack.control.clearance_qp import qp_rows, solve_qp

if TYPE_CHECKING:
    from anthro_stack.control.ik import ArmKinematics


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
        A, b = qp_rows(h, Jz, q, lower, upper, floors, tolerance, band)
        dq, _ = solve_qp(H, g, A, b)
        for j in range(n):
            q[j] = min(max(q[j] + dq[j], lower[j]), upper[j])
    point_heights(chain, q, hand, points, out, False)
    point_floors(xy, above, floor, box, object_offset, floors)
    return q, _deepest(h, floors) <= tolerance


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
    qp_rows,
    positions_clear,
)


class Clearance:
    """The clearance model of a robot's ``[clearance]`` (``controllers/controller.toml`` and
    the robot file) on its IK chain (``kin``: its :class:`~anthro_stack.control.ik.ArmKinematics`).
    One instance per command layer (it holds work buffers). ``hand_free``: the task lets the
    hand open, so ``free_hand_link_margins`` apply too (:meth:`ClearanceConfig.margins`)."""

    def __init__(
        self, kin: ArmKinematics, config: ClearanceConfig, hand_free: bool = False
    ) -> None:
        self.config = config
        robot, chain = kin.robot, kin.chain
        #: the robot whose links these are
        self.robot = robot
        #: each grown link's margin [m] (this model's: ``hand_free`` decides)
        self.margins = margins = config.margins(hand_free)
        self.points = ClearancePoints.from_urdf(robot, config.links, config.object_links, margins)
        #: the corners and rims alone: what the plan's check against the table needs (a box's
        #: lowest point is a corner; the object's boxes are tested whole)
        self.corners = (
            ClearancePoints.from_urdf(robot, config.links, (), margins)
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
        self.object_boxes = ClearanceBoxes.from_urdf(robot, config.object_links)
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
        return qp_rows(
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
        return bool(positions_clear(positions, self.path_args(start_height, keepout)))

    def path_args(self, start_height: float, keepout: Keepout | None = None) -> PathCheck:
        """What :func:`~anthro_stack.control.clearance_path.configuration_clear` checks
        :meth:`path_clear`'s configurations against, for a plan whose start's lowest point is
        at ``start_height`` [m] (for callers that check plans themselves): the corners above
        the table's floor, less the tolerance (a plan that starts below it, after contact, is
        held to no lower than its start), and the boxes that keep off the object
        (``keepout``; default: none)."""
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
