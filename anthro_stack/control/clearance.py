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

import itertools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numba import njit

from anthro_stack.config import ClearanceConfig
from anthro_stack.control.chain import Chain, joint_frames
from anthro_stack.paths import urdf_path
from anthro_stack.robot import ARM_JOINTS, HAND_JOINT

#: points around a collision cylinder's rim, at each end
RIM_POINTS = 8
#: a joint closer than this to a bound gets that bound as a row of the clearance QP [rad]
BOUND_BAND = 0.2


@dataclass(frozen=True)
class ClearancePoints:
    """Points fixed to the arm's links, each in the frame of the arm joint that carries it.

    Attributes:
        links: (m,) name of each point's link.
        joint: (m,) index in the 7-joint chain of the joint whose frame holds the point.
        local: (m, 3) the point in that joint's frame at hand opening 0 [m].
        hand_direction: (m, 3) its displacement per metre of hand opening, in the same frame
            (zero for points not on the hand joint's child link).
    """

    links: tuple[str, ...]
    joint: np.ndarray
    local: np.ndarray
    hand_direction: np.ndarray

    @classmethod
    def from_urdf(cls, links: tuple[str, ...]) -> ClearancePoints:
        """The corners of each link's collision boxes and the end rims of its cylinders."""
        path = urdf_path()
        model = pin.buildModelFromUrdf(str(path))
        shapes = _collision_shapes(path)
        hand_id = model.getJointId(HAND_JOINT)
        names, joints, local, direction = [], [], [], []
        for link in links:
            if not model.existFrame(link) or link not in shapes:
                valid = ", ".join(sorted(shapes))
                raise ValueError(
                    f"clearance.links: {link!r} has no collision shape; valid: {valid}"
                )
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
            for origin, corners in shapes[link]:
                for c in corners:
                    names.append(link)
                    joints.append(ARM_JOINTS.index(name))
                    local.append(to_joint.act(origin.act(c)))
                    direction.append(d)
        return cls(
            tuple(names),
            np.array(joints, dtype=np.int64),
            np.ascontiguousarray(local, dtype=np.float64),
            np.ascontiguousarray(direction, dtype=np.float64),
        )


def _hand_axis(path: object) -> np.ndarray:
    root = ET.parse(str(path)).getroot()
    for joint in root.iter("joint"):
        if joint.get("name") == HAND_JOINT:
            axis = joint.find("axis")
            return _floats(axis.get("xyz") if axis is not None else None, "1 0 0")
    raise ValueError(f"{path}: no joint {HAND_JOINT!r}")


def _floats(text: str | None, default: str) -> np.ndarray:
    return np.array([float(x) for x in (text or default).split()])


def _collision_shapes(path: object) -> dict[str, list[tuple[pin.SE3, list[np.ndarray]]]]:
    """Per link: (placement of the shape in the link frame, its sample points in the shape's
    frame) for every ``<collision>`` box and cylinder of the URDF."""
    root = ET.parse(str(path)).getroot()
    shapes: dict[str, list[tuple[pin.SE3, list[np.ndarray]]]] = {}
    for link in root.iter("link"):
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
                half = _floats(box.get("size"), "0 0 0") / 2
                pts = [np.array(s) * half for s in itertools.product((-1.0, 1.0), repeat=3)]
            elif cyl is not None:
                r, h = float(cyl.get("radius", 0)), float(cyl.get("length", 0)) / 2
                pts = [
                    np.array([r * math.cos(a), r * math.sin(a), z])
                    for z in (-h, h)
                    for a in np.linspace(0.0, 2 * math.pi, RIM_POINTS, endpoint=False)
                ]
            else:
                continue
            shapes.setdefault(link.get("name", ""), []).append((placement, pts))
    return shapes


@njit(cache=True)
def point_heights(
    R_joint: np.ndarray,
    p_joint: np.ndarray,
    axis: np.ndarray,
    q: np.ndarray,
    hand: float,
    joint: np.ndarray,
    local: np.ndarray,
    hand_direction: np.ndarray,
    h_out: np.ndarray,
    Jz_out: np.ndarray,
    with_jacobian: bool,
) -> None:
    """Heights of the points (into ``h_out``) and, optionally, d height / d q (``Jz_out``, m x n)
    for arm joints ``q`` [rad] and hand opening ``hand`` [m]."""
    n = q.size
    origins, axes_w, frames_R, frames_p = joint_frames(R_joint, p_joint, axis, q)
    x = np.empty(3)
    for k in range(joint.size):
        j = joint[k]
        for r in range(3):
            x[r] = frames_p[j, r]
            for c in range(3):
                x[r] += frames_R[j, r, c] * (local[k, c] + hand * hand_direction[k, c])
        h_out[k] = x[2]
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


@njit(cache=True)
def _qp_rows(
    h: np.ndarray,
    Jz: np.ndarray,
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    floor: float,
    tolerance: float,
    band: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The constraint rows A dq >= b of one clearance QP at ``q`` (heights ``h``, their
    Jacobian ``Jz``)."""
    n, m = q.size, h.size
    # rows: the points near the floor, and the bounds of the joints near one (the step is
    # small; every row costs the solver, and the answer is clipped into the bounds anyway)
    k = 0
    for i in range(m):
        if h[i] < floor + band:
            k += 1
    for j in range(n):
        k += (q[j] - lower[j] < BOUND_BAND) + (upper[j] - q[j] < BOUND_BAND)
    A = np.zeros((k, n))
    b = np.empty(k)
    r = 0
    for i in range(m):
        if h[i] < floor + band:
            A[r] = Jz[i]
            # aim slightly above the floor: the linearization undershoots on a curved path
            b[r] = floor + 0.5 * tolerance - h[i]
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
def _project(
    R_joint: np.ndarray,
    p_joint: np.ndarray,
    axis: np.ndarray,
    joint: np.ndarray,
    local: np.ndarray,
    hand_direction: np.ndarray,
    q0: np.ndarray,
    hand: float,
    J: np.ndarray,
    regularization: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    floor: float,
    tolerance: float,
    band: float,
    iterations: int,
) -> tuple[np.ndarray, bool]:
    """:meth:`Clearance.project`: the QP step, re-linearized up to ``iterations`` times.
    Returns (q, clear)."""
    n, m = q0.size, joint.size
    h = np.empty(m)
    Jz = np.empty((m, n))
    q = q0.copy()
    g = np.zeros(n)
    H = J.T @ J + regularization
    for _ in range(iterations):
        point_heights(R_joint, p_joint, axis, q, hand, joint, local, hand_direction, h, Jz, True)
        if h.min() >= floor - tolerance:
            return q, True
        A, b = _qp_rows(h, Jz, q, lower, upper, floor, tolerance, band)
        dq, _ = solve_qp(H, g, A, b)
        for j in range(n):
            q[j] = min(max(q[j] + dq[j], lower[j]), upper[j])
    point_heights(R_joint, p_joint, axis, q, hand, joint, local, hand_direction, h, Jz, False)
    return q, h.min() >= floor - tolerance


@njit(cache=True)
def _path_clear(
    R_joint: np.ndarray,
    p_joint: np.ndarray,
    axis: np.ndarray,
    joint: np.ndarray,
    local: np.ndarray,
    hand_direction: np.ndarray,
    positions: np.ndarray,
    floor: float,
) -> bool:
    """Whether no point is below ``floor`` in any row of ``positions`` (k x 8, the hand last)."""
    n = positions.shape[1] - 1
    h = np.empty(joint.size)
    Jz = np.empty((1, 1))
    for r in range(positions.shape[0]):
        q = np.ascontiguousarray(positions[r, :n])
        point_heights(
            R_joint, p_joint, axis, q, positions[r, n], joint, local, hand_direction, h, Jz, False
        )
        if h.min() < floor:
            return False
    return True


class Clearance:
    """The clearance model of ``controllers/anthro_arm.toml``'s ``[clearance]`` on the IK's
    chain. One instance per command layer (it holds work buffers)."""

    def __init__(self, chain: Chain, config: ClearanceConfig) -> None:
        self.config = config
        self.points = ClearancePoints.from_urdf(config.links)
        self.chain = chain
        self.floor = float(config.table_height + config.min_height)
        m, n = self.points.joint.size, chain.axis.shape[0]
        self._h = np.empty(m)
        self._Jz = np.empty((m, n))
        self._regularization = config.regularization * np.eye(n)
        # compile (or load) the kernels now, not inside a control loop
        self.heights(np.zeros(n), 0.0, jacobian=True)
        solve_qp(np.eye(n), np.zeros(n), np.eye(n), np.zeros(n))
        self.project(np.zeros(n), 0.0, np.eye(6, n), -np.ones(n), np.ones(n))
        self.qp(np.zeros(n), 0.0, np.eye(n), -np.ones(n), np.ones(n))
        self.path_clear(np.zeros((1, n + 1)), 0.0)

    def heights(self, q: np.ndarray, hand: float, jacobian: bool = False) -> np.ndarray:
        """Height of every point [m] at arm joints ``q`` and hand opening ``hand``."""
        c, pts = self.chain, self.points
        point_heights(
            c.R_joint, c.p_joint, c.axis, np.ascontiguousarray(q, dtype=np.float64), float(hand),
            pts.joint, pts.local, pts.hand_direction, self._h, self._Jz, jacobian,
        )  # fmt: skip
        return self._h

    def min_height(self, q: np.ndarray, hand: float) -> float:
        """The lowest point's height [m]."""
        return float(self.heights(q, hand).min())

    def project(
        self,
        q: np.ndarray,
        hand: float,
        task_jacobian: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
    ) -> tuple[np.ndarray, bool]:
        """``q`` moved the least (in the weighted hand-task metric) to clear the floor.

        Args:
            q: the IK's answer (7 arm joints) [rad]. hand: the hand opening it goes with [m].
            task_jacobian: the weighted 6 x 7 hand-task Jacobian at ``q``.
            lower, upper: the joint target bounds (7) [rad].

        Returns:
            (q', clear): ``q'`` within the bounds; ``clear`` when every point is at or above
            the floor (within ``clearance.tolerance``). ``q`` itself when it is clear already.
        """
        cfg = self.config
        c, pts = self.chain, self.points
        q_out, ok = _project(
            c.R_joint, c.p_joint, c.axis, pts.joint, pts.local, pts.hand_direction,
            np.ascontiguousarray(q, dtype=np.float64), float(hand),
            np.ascontiguousarray(task_jacobian, dtype=np.float64), self._regularization,
            np.ascontiguousarray(lower, dtype=np.float64),
            np.ascontiguousarray(upper, dtype=np.float64), self.floor, cfg.tolerance, cfg.band,
            cfg.max_iterations,
        )  # fmt: skip
        return q_out, bool(ok)

    def qp(
        self, q: np.ndarray, hand: float, H: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The first QP's constraint rows (A, b) that :meth:`project` solves at ``q`` (for
        benchmarks and tests)."""
        h = self.heights(q, hand, jacobian=True)
        return _qp_rows(
            h, self._Jz, np.ascontiguousarray(q, dtype=np.float64), lower, upper, self.floor,
            self.config.tolerance, self.config.band,
        )  # fmt: skip

    def path_clear(self, positions: np.ndarray, start_height: float) -> bool:
        """Whether every configuration of ``positions`` (k x 8, the hand last) is clear. A path
        that starts below the floor (after contact) counts as clear while it goes no lower than
        ``start_height``, the start's lowest point [m]."""
        floor = min(self.floor - self.config.tolerance, start_height)
        c, pts = self.chain, self.points
        clear = _path_clear(
            c.R_joint, c.p_joint, c.axis, pts.joint, pts.local, pts.hand_direction,
            np.ascontiguousarray(positions, dtype=np.float64), float(floor),
        )  # fmt: skip
        return bool(clear)
