"""The plan's check and the exact test of a collision box against an object, compiled.

:func:`configuration_clear` decides whether one configuration keeps the arm's corners and rims
above a floor and the boxes kept off the object out of the prism under its top;
:func:`positions_clear` runs it on the configurations sampled along a plan
(:meth:`anthro_stack.control.clearance.Clearance.path_clear`). :func:`box_overlaps_prism` is
the separating-axis test of an oriented box against that prism; :func:`box_state` gives each
box's lowest height and whether it reaches over the object's footprint (the keep-out's
floors, :mod:`anthro_stack.control.clearance`).

An object reaches these kernels packed as
:func:`anthro_stack.control.clearance.point_floors` takes it (``box``: centre x, centre y,
cos yaw, sin yaw, the footprint's half-extents, the object's top z; a negative half-extent is
no object, :data:`anthro_stack.control.clearance.NO_BOX`).

Units: m, rad; heights in the base frame.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from anthro_stack.control.chain import (
    Chain,
    JointFrames,
    frame_buffers,
    joint_frames,
    joint_frames_into,
    joint_heights_into,
)
from anthro_stack.control.clearance_points import ClearanceBoxes, PointsModel, box_world


class PathCheck(NamedTuple):
    """What :func:`configuration_clear` checks a configuration against
    (:meth:`~anthro_stack.control.clearance.Clearance.path_args`).

    Attributes:
        chain: the IK's chain.
        corners: the points held above ``floor`` (the corners and rims).
        floor: the floor no corner may be below [m].
        box: the object, packed (see the module's docstring; ``NO_BOX`` for none).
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
        Ra: (3, 3) a box's axes and ca: (3,) its centre (:func:`box_world`); Ra also the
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
            box_world(buffers.frames, boxes, k, hand, Ra, ca)
            if _box_overlaps_prism_into(Ra, ca, box_half[k], box, top, 1.0, sat):
                return False
    return True


@njit(cache=True)
def positions_clear(positions: np.ndarray, check: PathCheck) -> bool:
    """:func:`configuration_clear` of every row of ``positions`` (k x 8, the hand last)
    against ``check`` (:meth:`~anthro_stack.control.clearance.Clearance.path_args`)."""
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
    (``box`` packed, see the module's docstring). The separating-axis test of two oriented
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
    any height (``over``; ``box`` packed, see the module's docstring)."""
    half = boxes.half
    frames = joint_frames(chain, q)
    Ra, ca = np.empty((3, 3)), np.empty(3)
    for k in range(boxes.joint.size):
        box_world(frames, boxes, k, hand, Ra, ca)
        lowest[k] = ca[2] - (
            abs(Ra[2, 0]) * half[k, 0] + abs(Ra[2, 1]) * half[k, 1] + abs(Ra[2, 2]) * half[k, 2]
        )
        over[k] = box[4] >= 0.0 and box_overlaps_prism(Ra, ca, half[k], box, 1e3, 2e3)
