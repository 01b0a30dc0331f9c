r"""The clearance QP's compiled kernels: an exact solver of a small strictly convex QP
(:func:`solve_qp`) and the constraint rows of one clearance step (:func:`qp_rows`).

:func:`solve_qp` solves the QP as a least-distance program by Lawson-Hanson non-negative
least squares; it is checked against OSQP in the tests and, on the 7 arm joints, is faster
than a call through OSQP's Python interface (``anthro-stack bench ik`` times both).
:func:`anthro_stack.control.clearance.project_clear` builds and solves one QP per
re-linearization.

Units: m, rad.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: a joint closer than this to a bound gets that bound as a row of the clearance QP [rad]
BOUND_BAND = 0.2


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
def qp_rows(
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
