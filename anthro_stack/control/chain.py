r"""Compiled kinematics of a serial revolute chain: forward kinematics, the frame Jacobian and
the damped-least-squares IK loop, as numba kernels on the chain's arrays (:class:`Chain`, a
named tuple the kernels take whole).

The chain is read once from Pinocchio's model (:meth:`Chain.from_pinocchio`): per joint its
placement in the parent joint's frame and its rotation axis, and the placement of the tool
frame in the last joint's frame. Pinocchio stays the reference model; the tests compare these
kernels with ``pin.forwardKinematics`` / ``pin.computeFrameJacobian``. What the kernels buy is
the per-call cost: the IK runs every policy step inside the control loop, where ~10 Python-level
Pinocchio/numpy calls per iteration cost 2-5 us each on this kind of CPU.

Conventions: positions in m, angles in rad; the Jacobian is world-aligned, rows
(v_x, v_y, v_z, w_x, w_y, w_z), evaluated at the tool frame's origin.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numba import njit


class Chain(NamedTuple):
    """A serial chain of n revolute joints (C-contiguous float64 arrays; treat as read-only:
    numba dispatches writeable arrays faster). The kernels take it whole (a named tuple:
    numba reads its fields by name); its methods are for Python callers.

    Attributes:
        R_joint: (n, 3, 3) rotation of each joint's frame in its parent's at q = 0.
        p_joint: (n, 3) its origin in the parent's frame [m].
        axis: (n, 3) unit rotation axis in the joint's own frame.
        R_tool, p_tool: the tool frame in the last joint's frame.
    """

    R_joint: np.ndarray
    p_joint: np.ndarray
    axis: np.ndarray
    R_tool: np.ndarray
    p_tool: np.ndarray

    @classmethod
    def from_pinocchio(cls, model: pin.Model, frame_id: int) -> Chain:
        n = model.njoints - 1
        if model.nq != n or model.nv != n:
            raise ValueError("Chain needs a model of 1-DOF joints only")
        frame = model.frames[frame_id]
        if list(model.parents) != [0, *range(n)] or frame.parentJoint != n:
            raise ValueError("Chain needs a serial chain with the tool frame on its last joint")
        data = model.createData()
        pin.computeJointJacobians(model, data, pin.neutral(model))
        axes = []
        for i in range(1, n + 1):
            S = np.asarray(data.joints[i].S).ravel()
            if np.linalg.norm(S[:3]) > 1e-12 or abs(np.linalg.norm(S[3:]) - 1.0) > 1e-9:
                raise ValueError(f"joint {model.names[i]} is not revolute")
            axes.append(S[3:])
        arrays = (
            np.array([model.jointPlacements[i].rotation for i in range(1, n + 1)]),
            np.array([model.jointPlacements[i].translation for i in range(1, n + 1)]),
            np.array(axes),
            np.array(frame.placement.rotation),
            np.array(frame.placement.translation),
        )
        return cls(*(np.ascontiguousarray(a, dtype=np.float64) for a in arrays))

    def _evaluate(
        self, q: np.ndarray, with_jacobian: bool
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        J = np.empty((6, self.axis.shape[0]))
        R, p = np.empty((3, 3)), np.empty(3)
        forward_kinematics(self, np.ascontiguousarray(q, dtype=np.float64), R, p, J, with_jacobian)
        return R, p, J

    def forward(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tool rotation (3, 3) and position (3,) at ``q``."""
        R, p, _ = self._evaluate(q, False)
        return R, p

    def forward_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tool rotation, position and world-aligned Jacobian at ``q`` in one pass."""
        return self._evaluate(q, True)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """World-aligned 6 x n Jacobian of the tool frame at ``q``."""
        _, _, J = self._evaluate(q, True)
        return J


class JointFrames(NamedTuple):
    """Every joint's world frame at one configuration (:func:`joint_frames_into`'s output)
    and the scratch it works in.

    Attributes:
        origins: (n, 3) each joint's origin [m].
        axes: (n, 3) its rotation axis in the world.
        R: (n, 3, 3) the rotation of the frame after the joint's rotation, in which the links
            it carries are fixed; p: (n, 3) that frame's origin [m].
        work: (4, 3, 3) scratch.
    """

    origins: np.ndarray
    axes: np.ndarray
    R: np.ndarray
    p: np.ndarray
    work: np.ndarray


class IKModel(NamedTuple):
    r"""The damped-least-squares solve's bounds and settings (:func:`dls_solve`).

    Attributes:
        lower, upper: (n,) joint limits [rad].
        posture: (n,) the null-space task's posture [rad].
        orientation_weight: the orientation rows' weight [m/rad]; 0 solves position only.
        posture_gain: null-space pull towards the posture per iteration [1].
        damping: base damping :math:`\lambda_0` [1].
        lm_coef: Levenberg-Marquardt's share of the squared error in the damping [1].
        position_tolerance [m], orientation_tolerance [rad]: converged below both.
        max_iterations: iterations of one solve.
    """

    lower: np.ndarray
    upper: np.ndarray
    posture: np.ndarray
    orientation_weight: float
    posture_gain: float
    damping: float
    lm_coef: float
    position_tolerance: float
    orientation_tolerance: float
    max_iterations: int


@njit(cache=True)
def _axis_rotation(axis: np.ndarray, angle: float, out: np.ndarray) -> None:
    """Rodrigues: the rotation by ``angle`` about unit ``axis``, written into ``out``."""
    x, y, z = axis[0], axis[1], axis[2]
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    out[0, 0] = c + x * x * t
    out[0, 1] = x * y * t - z * s
    out[0, 2] = x * z * t + y * s
    out[1, 0] = y * x * t + z * s
    out[1, 1] = c + y * y * t
    out[1, 2] = y * z * t - x * s
    out[2, 0] = z * x * t - y * s
    out[2, 1] = z * y * t + x * s
    out[2, 2] = c + z * z * t


@njit(cache=True)
def frame_buffers(n: int) -> JointFrames:
    """Empty :class:`JointFrames` for ``n`` joints."""
    return JointFrames(
        np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3)),
        np.empty((4, 3, 3)),
    )  # fmt: skip


@njit(cache=True)
def joint_frames(chain: Chain, q: np.ndarray) -> JointFrames:
    """Every joint's world frame at ``q`` (:class:`JointFrames`).

    Written as scalar loops: numpy-style small-matrix products inside numba allocate and go
    through BLAS, ~1 us each, which would dominate a 7-joint chain.
    """
    frames = frame_buffers(q.size)
    joint_frames_into(chain, q, frames)
    return frames


@njit(cache=True)
def joint_frames_into(chain: Chain, q: np.ndarray, frames: JointFrames) -> None:
    """:func:`joint_frames` into ``frames``: no allocation, for loops over many configurations
    (a plan's samples)."""
    R_joint, p_joint, axis = chain.R_joint, chain.p_joint, chain.axis
    origins, axes_w, frames_R, frames_p = frames.origins, frames.axes, frames.R, frames.p
    n = q.size
    work = frames.work
    R, tmp, rot, p = work[0], work[1], work[2], work[3, 0]
    for r in range(3):
        p[r] = 0.0
        for c in range(3):
            R[r, c] = 1.0 if r == c else 0.0
    for i in range(n):
        # p += R p_joint[i]; R = R R_joint[i]
        for r in range(3):
            p[r] += R[r, 0] * p_joint[i, 0] + R[r, 1] * p_joint[i, 1] + R[r, 2] * p_joint[i, 2]
        for r in range(3):
            for c in range(3):
                tmp[r, c] = (
                    R[r, 0] * R_joint[i, 0, c]
                    + R[r, 1] * R_joint[i, 1, c]
                    + R[r, 2] * R_joint[i, 2, c]
                )
        for r in range(3):
            origins[i, r] = p[r]
            axes_w[i, r] = tmp[r, 0] * axis[i, 0] + tmp[r, 1] * axis[i, 1] + tmp[r, 2] * axis[i, 2]
        _axis_rotation(axis[i], q[i], rot)
        for r in range(3):
            for c in range(3):
                R[r, c] = tmp[r, 0] * rot[0, c] + tmp[r, 1] * rot[1, c] + tmp[r, 2] * rot[2, c]
            frames_p[i, r] = p[r]
        frames_R[i] = R


@njit(cache=True)
def joint_heights_into(
    chain: Chain, q: np.ndarray, rows: np.ndarray, heights: np.ndarray, rot: np.ndarray
) -> None:
    """The third rows of :func:`joint_frames_into`'s ``R`` (into ``rows``, n x 3) and the
    heights of its ``p`` (``heights``, n), with ``rot`` (3, 3) as scratch: the heights of
    points fixed in the frames, for a third of the work. Each product's third row needs only
    the third row of its left factor, so these are the same operations in the same order as
    there: the same numbers bit for bit."""
    R_joint, p_joint, axis = chain.R_joint, chain.p_joint, chain.axis
    z0, z1, z2 = 0.0, 0.0, 1.0  # (the identity's third row)
    pz = 0.0
    for i in range(q.size):
        pz += z0 * p_joint[i, 0] + z1 * p_joint[i, 1] + z2 * p_joint[i, 2]
        t0 = z0 * R_joint[i, 0, 0] + z1 * R_joint[i, 1, 0] + z2 * R_joint[i, 2, 0]
        t1 = z0 * R_joint[i, 0, 1] + z1 * R_joint[i, 1, 1] + z2 * R_joint[i, 2, 1]
        t2 = z0 * R_joint[i, 0, 2] + z1 * R_joint[i, 1, 2] + z2 * R_joint[i, 2, 2]
        _axis_rotation(axis[i], q[i], rot)
        z0 = t0 * rot[0, 0] + t1 * rot[1, 0] + t2 * rot[2, 0]
        z1 = t0 * rot[0, 1] + t1 * rot[1, 1] + t2 * rot[2, 1]
        z2 = t0 * rot[0, 2] + t1 * rot[1, 2] + t2 * rot[2, 2]
        rows[i, 0], rows[i, 1], rows[i, 2] = z0, z1, z2
        heights[i] = pz


@njit(cache=True)
def forward_kinematics(
    chain: Chain,
    q: np.ndarray,
    R_out: np.ndarray,
    p_out: np.ndarray,
    J_out: np.ndarray,
    with_jacobian: bool,
) -> None:
    """Tool pose (into ``R_out``, ``p_out``) and, optionally, its world-aligned Jacobian
    (``J_out``, 6 x n)."""
    R_tool, p_tool = chain.R_tool, chain.p_tool
    n = q.size
    frames = joint_frames(chain, q)
    origins, axes_w = frames.origins, frames.axes
    R, p = frames.R[n - 1], frames.p[n - 1]
    for r in range(3):
        p_out[r] = p[r] + R[r, 0] * p_tool[0] + R[r, 1] * p_tool[1] + R[r, 2] * p_tool[2]
        for c in range(3):
            R_out[r, c] = R[r, 0] * R_tool[0, c] + R[r, 1] * R_tool[1, c] + R[r, 2] * R_tool[2, c]
    if with_jacobian:
        for i in range(n):
            z = axes_w[i]
            r0 = p_out[0] - origins[i, 0]
            r1 = p_out[1] - origins[i, 1]
            r2 = p_out[2] - origins[i, 2]
            J_out[0, i] = z[1] * r2 - z[2] * r1
            J_out[1, i] = z[2] * r0 - z[0] * r2
            J_out[2, i] = z[0] * r1 - z[1] * r0
            J_out[3, i] = z[0]
            J_out[4, i] = z[1]
            J_out[5, i] = z[2]


@njit(cache=True)
def rotation_rpy(R: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """Roll, pitch, yaw [rad] of rotation ``R`` (3, 3) into ``out`` (3): R = Rz(yaw) Ry(pitch)
    Rx(roll), pitch in [-pi/2, pi/2]. Pinocchio's ``rpy.matrixToRpy`` bit for bit (Eigen's
    ``eulerAngles(2, 1, 0)``, reversed, folded into that range), the same operations in the
    same order (``tests/control/test_chain.py``)."""
    yaw = math.atan2(R[1, 0], R[0, 0])
    c2 = math.sqrt(R[2, 2] * R[2, 2] + R[2, 1] * R[2, 1])
    if yaw < 0.0:
        yaw += math.pi
        pitch = math.atan2(-R[2, 0], -c2)
    else:
        pitch = math.atan2(-R[2, 0], c2)
    s1, c1 = math.sin(yaw), math.cos(yaw)
    roll = math.atan2(s1 * R[0, 2] - c1 * R[1, 2], c1 * R[1, 1] - s1 * R[0, 1])
    if pitch < -math.pi / 2:
        pitch += 2 * math.pi
    if pitch > math.pi / 2:
        pitch = math.pi - pitch
        roll = roll + math.pi if roll < 0.0 else roll - math.pi
        yaw -= math.pi
    out[0], out[1], out[2] = roll, pitch, yaw


@njit(cache=True)
def log3(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix."""
    cos_t = min(max((R[0, 0] + R[1, 1] + R[2, 2] - 1.0) / 2.0, -1.0), 1.0)
    theta = math.acos(cos_t)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if theta < 1e-6:
        return 0.5 * w  # sin(theta) ~ theta: the first-order term
    if math.pi - theta > 1e-4:
        return w * (theta / (2.0 * math.sin(theta)))
    # Near pi the antisymmetric part vanishes: the axis from the diagonal of (R + I) / 2.
    axis = np.empty(3)
    for k in range(3):
        axis[k] = math.sqrt(max((R[k, k] + 1.0) / 2.0, 0.0))
    k = int(np.argmax(axis))
    for m in range(3):
        if m != k:
            axis[m] = (R[k, m] + R[m, k]) / (4.0 * axis[k])
    if axis @ w < 0.0:
        axis = -axis
    return axis / math.sqrt(axis @ axis) * theta


@njit(cache=True)
def _orientation_error(R: np.ndarray, R_target: np.ndarray) -> np.ndarray:
    """log(R* R^T), world-aligned [rad]."""
    M = np.empty((3, 3))
    for r in range(3):
        for c in range(3):
            M[r, c] = R_target[r, 0] * R[c, 0] + R_target[r, 1] * R[c, 1] + R_target[r, 2] * R[c, 2]
    return log3(M)


@njit(cache=True)
def _solve_spd(A: np.ndarray, b: np.ndarray, x: np.ndarray) -> None:
    """x = A^-1 b for a small symmetric positive definite A (Cholesky; A is overwritten)."""
    m = b.size
    for j in range(m):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        d = math.sqrt(max(d, 1e-300))
        A[j, j] = d
        for i in range(j + 1, m):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / d
    for i in range(m):  # L y = b
        s = b[i]
        for k in range(i):
            s -= A[i, k] * x[k]
        x[i] = s / A[i, i]
    for i in range(m - 1, -1, -1):  # L^T x = y
        s = x[i]
        for k in range(i + 1, m):
            s -= A[k, i] * x[k]
        x[i] = s / A[i, i]


@njit(cache=True)
def dls_solve(
    chain: Chain, q0: np.ndarray, R_target: np.ndarray, p_target: np.ndarray, model: IKModel
) -> tuple[np.ndarray, float, float, int]:
    """Damped least squares from ``q0`` with an active set for the joint limits (the step of
    :mod:`anthro_stack.control.ik`; bounds and settings: ``model``); returns (best q, its
    position error [m], its orientation error [rad], iterations)."""
    lower, upper, posture = model.lower, model.upper, model.posture
    w_o, posture_gain, damping = model.orientation_weight, model.posture_gain, model.damping
    lm_coef, max_iterations = model.lm_coef, model.max_iterations
    position_tolerance = model.position_tolerance
    orientation_tolerance = model.orientation_tolerance
    n = q0.size
    q = np.minimum(np.maximum(q0, lower), upper)
    R = np.empty((3, 3))
    p = np.empty(3)
    J = np.empty((6, n))
    e = np.empty(6)
    r = np.empty(6)
    x = np.empty(6)
    A = np.empty((6, 6))
    null = np.empty(n)
    dq = np.empty(n)
    q_base = np.empty(n)
    q_new = np.empty(n)
    free = np.empty(n, dtype=np.bool_)
    best_q = q.copy()
    best_ep, best_eo = np.inf, np.inf
    it = 0
    for it in range(max_iterations + 1):
        forward_kinematics(chain, q, R, p, J, True)
        e_o = _orientation_error(R, R_target)
        for k in range(3):
            e[k] = p_target[k] - p[k]
            e[3 + k] = w_o * e_o[k]
        ep = math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
        eo = math.sqrt(e_o[0] ** 2 + e_o[1] ** 2 + e_o[2] ** 2)
        # rank answers by position error first, 1 rad counted as 0.1 m
        if ep + 0.1 * eo < best_ep + 0.1 * best_eo:
            best_q[:] = q
            best_ep, best_eo = ep, eo
        if (ep < position_tolerance and (w_o == 0.0 or eo < orientation_tolerance)) or (
            it == max_iterations
        ):
            break
        for k in range(n):
            J[3, k] *= w_o
            J[4, k] *= w_o
            J[5, k] *= w_o
            null[k] = posture_gain * (posture[k] - q[k])
            free[k] = True
            q_base[k] = q[k]
        lam2 = damping * damping + lm_coef * (ep * ep + (w_o * eo) ** 2)
        # dq = n + J_f^T (J_f J_f^T + lam2 I)^-1 (e - J_f n) on the free joints; a joint whose
        # step would cross its limit is pinned there and the step re-solved with the others.
        while True:
            for a in range(6):
                s = e[a]
                for k in range(n):
                    if free[k]:
                        s -= J[a, k] * null[k]
                r[a] = s
                for b in range(a + 1):
                    s = lam2 if a == b else 0.0
                    for k in range(n):
                        if free[k]:
                            s += J[a, k] * J[b, k]
                    A[a, b] = s
                    A[b, a] = s
            _solve_spd(A, r, x)
            crossed = False
            for k in range(n):
                if free[k]:
                    dq[k] = null[k] + (
                        J[0, k] * x[0]
                        + J[1, k] * x[1]
                        + J[2, k] * x[2]
                        + J[3, k] * x[3]
                        + J[4, k] * x[4]
                        + J[5, k] * x[5]
                    )
                else:
                    dq[k] = 0.0
                q_new[k] = q_base[k] + dq[k]
            for k in range(n):
                if free[k] and (q_new[k] < lower[k] or q_new[k] > upper[k]):
                    q_base[k] = lower[k] if q_new[k] < lower[k] else upper[k]
                    free[k] = False
                    crossed = True
            if not crossed:
                break
            if not free.any():
                q_new[:] = q_base
                break
        for k in range(n):
            q[k] = min(max(q_new[k], lower[k]), upper[k])
    return best_q, best_ep, best_eo, it


@njit(cache=True)
def _pose_distance(
    chain: Chain, q: np.ndarray, R_target: np.ndarray, p_target: np.ndarray
) -> float:
    R = np.empty((3, 3))
    p = np.empty(3)
    J = np.empty((6, q.size))
    forward_kinematics(chain, q, R, p, J, False)
    w = _orientation_error(R, R_target)
    d = p_target - p
    return math.sqrt(d @ d) + 0.1 * math.sqrt(w @ w)


@njit(cache=True)
def is_rotation(R: np.ndarray, tol: float) -> bool:
    """Orthonormal (within ``tol``) with determinant +1."""
    for i in range(3):
        for j in range(i, 3):
            dot = R[i, 0] * R[j, 0] + R[i, 1] * R[j, 1] + R[i, 2] * R[j, 2]
            if abs(dot - (1.0 if i == j else 0.0)) > tol:
                return False
    det = (
        R[0, 0] * (R[1, 1] * R[2, 2] - R[1, 2] * R[2, 1])
        - R[0, 1] * (R[1, 0] * R[2, 2] - R[1, 2] * R[2, 0])
        + R[0, 2] * (R[1, 0] * R[2, 1] - R[1, 1] * R[2, 0])
    )
    return det > 0.0
