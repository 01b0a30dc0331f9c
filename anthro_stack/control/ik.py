r"""Whole-arm inverse kinematics for the hand's grasp point (``ee``), position and orientation.

One entry point, :func:`solve_ik`, two backends behind it:

``pinocchio``
    Damped least squares (Levenberg-Marquardt) on the 6-D pose error with a null-space posture
    task, and joint limits as an *active set*: a joint whose step would cross its limit is pinned
    at the limit and the step is re-solved with the remaining joints, so the returned solution
    never leaves ``[lower, upper]`` and a limit does not stall the other joints. Per iteration:

    .. math::
        e = W \begin{bmatrix} p^* - p \\ \log(R^* R^\top) \end{bmatrix},\quad
        \Delta q = J_f^\top (J_f J_f^\top + \lambda^2 I)^{-1} e
                  + (I - J_f^{+} J_f)\, k_n (q_{post} - q)

    with :math:`J_f` the weighted world-aligned frame Jacobian restricted to free joints and
    :math:`\lambda^2 = \lambda_0^2 + \|e\|^2`. If it stalls (a local minimum against a limit),
    it restarts from the next seed posture.

    The chain (joint placements and axes) is Pinocchio's reduced model of the URDF; the loop
    runs compiled on it (:mod:`anthro_stack.control.chain`, numba), checked against
    Pinocchio's own kinematics in the tests.

``placo``
    PlaCo's QP-based ``KinematicsSolver``: a soft frame task on ``ee``, a posture task, joint
    position limits and joint velocity limits (``solver.dt`` = ``options.dt``), iterated.

The settings of both are :class:`~anthro_stack.config.IKConfig` (the ``[ik]`` section of
``controllers/controller.toml``); the orientation the command layer holds is the robot file's
``[orientation]``.

``auto`` runs ``pinocchio`` and, if it fails from every seed,
``placo`` as a second opinion; the better of the two answers is returned.

Units: positions in m, angles in rad, in the arm's base frame (the scene's world frame).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numba import njit

from anthro_stack.config import IKConfig
from anthro_stack.control.chain import (
    Chain,
    IKModel,
    _pose_distance,
    dls_solve,
    is_rotation,
)
from anthro_stack.robot import RobotSpec


class IKStatus(enum.Enum):
    """Outcome of a solve. Every status comes with a finite, in-limit joint vector."""

    CONVERGED = "converged"
    #: Not converged and at least one joint at its limit in the returned solution.
    JOINT_LIMIT = "joint_limit"
    #: Not converged: the nearest solution found is returned.
    UNREACHABLE = "unreachable"


@dataclass(frozen=True)
class IKResult:
    """A solve's answer: ``q`` (the arm's joints, rad) is always finite and within limits."""

    q: np.ndarray
    status: IKStatus
    position_error: float
    orientation_error: float
    iterations: int
    backend: str

    @property
    def converged(self) -> bool:
        return self.status is IKStatus.CONVERGED

    @property
    def redundancy(self) -> int:
        """The joints beyond the 6 that a pose (position and orientation) constrains: the null
        space the posture task moves in. 0 on a 6-joint arm: it has none, and a pose it cannot
        reach exactly is traded between position and orientation by ``[ik]
        orientation_weight`` alone."""
        return max(int(self.q.size) - 6, 0)


@dataclass
class ArmKinematics:
    """Pinocchio model of a robot's arm joints (:class:`~anthro_stack.robot.RobotSpec`; the
    gripper's joints are locked, they do not move the end-effector frame).

    ``frame`` (default, "": the robot's ``ee_frame``) and ``posture`` (default, empty: its home
    pose) may be given. Holds the model and its data buffers; one instance per thread.
    """

    robot: RobotSpec
    frame: str = ""
    posture: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: restart seeds by (seed, count), drawn on first use (:func:`_restart_seeds`)
    restart_seeds: dict[tuple[int, int], np.ndarray] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    #: :func:`solve_seeded`'s models by settings, built on first use (:func:`seeded_models`)
    models: dict[IKConfig, tuple[IKModel, SeedModel]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        robot = self.robot
        self.frame = self.frame or robot.ee_frame
        full = pin.buildModelFromUrdf(str(robot.urdf_path))
        locked = [full.getJointId(n) for n in full.names[1:] if n not in robot.arm_joints]
        self.model = pin.buildReducedModel(full, locked, pin.neutral(full))
        names = tuple(self.model.names[1:])
        if names != robot.arm_joints:
            raise RuntimeError(f"URDF arm joints {names} differ from {robot.arm_joints}")
        self.data = self.model.createData()
        if not self.model.existFrame(self.frame):
            valid = sorted({f.name for f in self.model.frames} - {"universe"})
            raise ValueError(f"unknown frame {self.frame!r}; valid frames: {', '.join(valid)}")
        self.frame_id = self.model.getFrameId(self.frame)
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        self.max_velocity = self.model.velocityLimit.copy()
        self.posture = np.ascontiguousarray(
            robot.home if self.posture.size == 0 else self.posture, dtype=np.float64
        )
        self.chain = Chain.from_pinocchio(self.model, self.frame_id)
        # Built now, not on the first cold solve: that solve may come inside a control loop,
        # where a ~0.1 s stall makes the motors time out. For the same reason the compiled
        # kernels are loaded here with one solve.
        _ = self.seed_library
        R, p = self.chain.forward(self.posture)
        solve_ik(self, self.posture, p, R, IKConfig(backend="pinocchio", max_iterations=1))

    def frame_position(self, q: np.ndarray) -> np.ndarray:
        """World (base) position of :attr:`frame` at ``q`` [m] (compiled chain, ~1 us)."""
        _, p = self.chain.forward(q)
        return p

    def frame_pose(self, q: np.ndarray) -> pin.SE3:
        """World (base) pose of :attr:`frame` at ``q``."""
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, self.frame_id).copy()

    def frame_jacobian(self, q: np.ndarray) -> np.ndarray:
        """6x7 Jacobian of :attr:`frame`, world-aligned: rows (v_x, v_y, v_z, w_x, w_y, w_z)."""
        return pin.computeFrameJacobian(
            self.model, self.data, q, self.frame_id, pin.LOCAL_WORLD_ALIGNED
        )

    @cached_property
    def _placo(self) -> _PlacoBackend:
        return _PlacoBackend(self.robot, self.frame, self.posture)

    @cached_property
    def seed_library(self) -> SeedLibrary:
        """Solutions of 4096 random in-limit configurations, for cold starts (built once)."""
        return SeedLibrary.build(self, 4096, np.random.default_rng(0))


#: edge of the seed library's grid cells over the stored hand positions [m]
SEED_CELL = 0.1


class SeedGrid(NamedTuple):
    """The seed library's rows and the grid over their positions (:func:`_nearest_in_grid`).

    Attributes:
        features: (r, 12) each row's pose feature (:meth:`SeedLibrary.feature`).
        configurations: (r, n) each row's joint angles [rad].
        origin: (3,) the grid's lowest corner [m]; cells: (3,) its cells per axis.
        order: (r,) the rows in cell order; starts: (cells + 1,) each cell's first in it.
        cell: the cells' edge [m].
    """

    features: np.ndarray
    configurations: np.ndarray
    origin: np.ndarray
    cells: np.ndarray
    order: np.ndarray
    starts: np.ndarray
    cell: float


@dataclass(frozen=True)
class SeedLibrary:
    """Known (pose, q) pairs; the nearest one seeds a solve whose start is far from the target.

    Poses are compared by a 12-D feature: position [m] and the rotation matrix scaled by
    0.1 m (so 1 rad of orientation difference counts roughly like 0.1 m of position). The
    search visits the rows by a grid over their positions (:func:`_nearest_in_grid`), nearest
    cells first, and stops where no further cell can hold a nearer pose: the row a scan of all
    of them returns (:func:`_nearest_row`), at a few percent of its cost.
    """

    features: np.ndarray
    configurations: np.ndarray
    #: the rows and the grid over their positions, as the compiled search takes them
    grid: SeedGrid = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        positions = self.features[:, :3]
        origin = positions.min(axis=0)
        index = np.floor((positions - origin) / SEED_CELL).astype(np.int64)
        cells = index.max(axis=0) + 1
        flat = (index[:, 0] * cells[1] + index[:, 1]) * cells[2] + index[:, 2]
        order = np.argsort(flat, kind="stable")  # (rows of one cell in index order)
        starts = np.searchsorted(flat[order], np.arange(int(np.prod(cells)) + 1))
        c = np.ascontiguousarray
        grid = SeedGrid(
            self.features, self.configurations, c(origin), c(cells), c(order), c(starts),
            SEED_CELL,
        )  # fmt: skip
        object.__setattr__(self, "grid", grid)

    @staticmethod
    def feature(R: np.ndarray, p: np.ndarray) -> np.ndarray:
        return np.concatenate((p, 0.1 * R.ravel()))

    @classmethod
    def build(cls, kin: ArmKinematics, n: int, rng: np.random.Generator) -> SeedLibrary:
        Q = kin.lower + (kin.upper - kin.lower) * rng.random((n, kin.lower.size))
        F = np.array([cls.feature(*kin.chain.forward(q)) for q in Q])
        library = cls(np.ascontiguousarray(F), Q)
        library.nearest(np.eye(3), np.zeros(3))  # compile the search now, not in a solve
        return library

    def nearest(self, R: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, float]:
        """The stored configuration nearest to pose (R, p) and its feature distance."""
        i, d = _nearest_in_grid(self.grid, np.ascontiguousarray(R), np.ascontiguousarray(p))
        return self.configurations[i], d


@njit(cache=True)
def _feature(R: np.ndarray, p: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    f = np.empty(12)
    f[:3] = p
    for r in range(3):
        for c in range(3):
            f[3 + 3 * r + c] = 0.1 * R[r, c]
    return f


@njit(cache=True)
def _nearest_row(F: np.ndarray, R: np.ndarray, p: np.ndarray) -> tuple[int, float]:
    """Index of the row of F nearest to the feature of (R, p), and the distance: a compiled
    linear scan with early exit (the reference :func:`_nearest_in_grid` is tested against;
    for 4096 x 12 numbers several times faster than a scipy k-d tree query)."""
    f = _feature(R, p)
    best, best_d2 = 0, np.inf
    for i in range(F.shape[0]):
        d2 = 0.0
        for k in range(12):
            diff = F[i, k] - f[k]
            d2 += diff * diff
            if d2 >= best_d2:
                break
        if d2 < best_d2:
            best, best_d2 = i, d2
    return best, math.sqrt(best_d2)


@njit(cache=True)
def _nearest_in_grid(  # pragma: no cover - compiled
    grid: SeedGrid, R: np.ndarray, p: np.ndarray
) -> tuple[int, float]:
    """:func:`_nearest_row`'s answer (the nearest row, the lowest index among equals) by
    rings of grid cells around the query's: a cell r rings out holds positions at least
    (r - 1) cells away, and the feature distance is at least the position distance, so the
    search ends at the first ring that cannot beat the best row found."""
    F, order, starts = grid.features, grid.order, grid.starts
    origin, cells, cell = grid.origin, grid.cells, grid.cell
    f = _feature(R, p)
    c0 = np.empty(3, dtype=np.int64)
    reach = 0
    for k in range(3):
        c0[k] = math.floor((p[k] - origin[k]) / cell)
        reach = max(reach, abs(c0[k]), abs(cells[k] - 1 - c0[k]))
    best, best_d2 = -1, np.inf
    for ring in range(reach + 1):
        gap = (ring - 1) * cell - 1e-9  # (a margin for the cells' rounding)
        if best >= 0 and gap > 0.0 and gap * gap > best_d2:
            break
        for x in range(max(c0[0] - ring, 0), min(c0[0] + ring, cells[0] - 1) + 1):
            for y in range(max(c0[1] - ring, 0), min(c0[1] + ring, cells[1] - 1) + 1):
                on_shell = abs(x - c0[0]) == ring or abs(y - c0[1]) == ring
                for z in range(max(c0[2] - ring, 0), min(c0[2] + ring, cells[2] - 1) + 1):
                    if not on_shell and abs(z - c0[2]) != ring:
                        continue
                    c = (x * cells[1] + y) * cells[2] + z
                    for j in range(starts[c], starts[c + 1]):
                        i = order[j]
                        d2 = 0.0
                        for k in range(12):
                            diff = F[i, k] - f[k]
                            d2 += diff * diff
                            if d2 > best_d2:
                                break
                        if d2 < best_d2 or (d2 == best_d2 and i < best):
                            best, best_d2 = i, d2
    return best, math.sqrt(best_d2)


def quaternion_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a rotation matrix (PyBullet's order)."""
    return np.asarray(pin.Quaternion(np.asarray(R, dtype=float)).coeffs()).copy()


def check_finite(name: str, value: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """Return ``value`` as float array of ``shape``; raise ValueError naming ``name`` otherwise."""
    arr = np.ascontiguousarray(value, dtype=np.float64)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite, got {arr}")
    return arr


def _float_array(name: str, value: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.ascontiguousarray(value, dtype=np.float64)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    return arr


@njit(cache=True)
def invalid_input(  # pragma: no cover - compiled
    q: np.ndarray, p: np.ndarray, R: np.ndarray, tol: float
) -> bool:
    """Whether an entry of ``q``, ``p`` or ``R`` is not finite or ``R`` is not a rotation."""
    for x in q:
        if not math.isfinite(x):
            return True
    for x in p:
        if not math.isfinite(x):
            return True
    for i in range(3):
        for j in range(3):
            if not math.isfinite(R[i, j]):
                return True
    return not is_rotation(R, tol)


def pose_error(
    kin: ArmKinematics, q: np.ndarray, target: pin.SE3, w_o: float
) -> tuple[np.ndarray, float, float]:
    """Weighted 6-D error (world-aligned) at ``q``, the position error [m] and angle error [rad]."""
    pin.forwardKinematics(kin.model, kin.data, q)
    current = pin.updateFramePlacement(kin.model, kin.data, kin.frame_id)
    return _error(current, target, w_o)


def _error(current: pin.SE3, target: pin.SE3, w_o: float) -> tuple[np.ndarray, float, float]:
    e_p = target.translation - current.translation
    e_o = pin.log3(target.rotation @ current.rotation.T)
    ep, eo = math.sqrt(e_p @ e_p), math.sqrt(e_o @ e_o)
    return np.concatenate((e_p, w_o * e_o)), ep, eo


def _converged(ep: float, eo: float, w_o: float, opt: IKConfig) -> bool:
    return ep < opt.position_tolerance and (w_o == 0 or eo < opt.orientation_tolerance)


#: Levenberg-Marquardt's share of the squared error in the damping (:func:`dls_solve`)
_LM_COEF = 0.1


def _restart_seeds(kin: ArmKinematics, opt: IKConfig) -> np.ndarray:
    """The restart seeds of ``opt`` (drawn once per model and seed: the same every solve, and
    a generator costs more to build than a warm solve takes)."""
    key = (opt.seed, opt.max_restarts)
    seeds = kin.restart_seeds.get(key)
    if seeds is None:
        rng = np.random.default_rng(opt.seed)
        span = kin.upper - kin.lower
        # Seeds drawn from the middle 60 % of each range, around which the arm works.
        seeds = kin.lower + span * (0.2 + 0.6 * rng.random((opt.max_restarts, kin.lower.size)))
        # (left writable: a read-only array is another type to the compiled solver; nothing
        # writes to a seed, dls_solve starts from a clipped copy)
        kin.restart_seeds[key] = seeds
    return seeds


def _status(q: np.ndarray, kin: ArmKinematics, ep: float, eo: float, opt: IKConfig) -> IKStatus:
    if _converged(ep, eo, opt.orientation_weight, opt):
        return IKStatus.CONVERGED
    at_limit = bool(((q <= kin.lower + 1e-9) | (q >= kin.upper - 1e-9)).any())
    return IKStatus.JOINT_LIMIT if at_limit else IKStatus.UNREACHABLE


class SeedModel(NamedTuple):
    """Where :func:`solve_seeded` starts its solves from.

    Attributes:
        use_library: a cold start (farther than ``distance`` from the target) begins at the
            library's nearest solution.
        distance: the pose-feature distance [m] beyond which a start counts as cold.
        library: the seed library's rows and grid.
        restarts: (k, n) the restart seeds [rad], tried in order after a stall.
    """

    use_library: bool
    distance: float
    library: SeedGrid
    restarts: np.ndarray


def seeded_models(kin: ArmKinematics, opt: IKConfig) -> tuple[IKModel, SeedModel]:
    """:func:`solve_seeded`'s models of ``opt`` on ``kin``: the limits, the posture and the
    settings; the seed library and the restart seeds (built once per settings)."""
    models = kin.models.get(opt)
    if models is None:
        lib = kin.seed_library  # (built with the model; searched only with opt.seed_library)
        model = IKModel(
            kin.lower, kin.upper, kin.posture, float(opt.orientation_weight),
            float(opt.posture_gain), float(opt.damping), _LM_COEF,
            float(opt.position_tolerance), float(opt.orientation_tolerance),
            int(opt.max_iterations),
        )  # fmt: skip
        seeds = SeedModel(
            bool(opt.seed_library), float(opt.seed_distance), lib.grid, _restart_seeds(kin, opt)
        )
        models = kin.models[opt] = (model, seeds)
    return models


def _solve_pinocchio(
    kin: ArmKinematics, q0: np.ndarray, R: np.ndarray, p: np.ndarray, opt: IKConfig
) -> IKResult:
    q, ep, eo, total, _ = solve_seeded(kin.chain, q0, R, p, *seeded_models(kin, opt))
    return IKResult(q, _status(q, kin, ep, eo, opt), ep, eo, total, "pinocchio")


@njit(cache=True)
def solve_seeded(  # pragma: no cover - compiled
    chain: Chain,
    q0: np.ndarray,
    R: np.ndarray,
    p: np.ndarray,
    model: IKModel,
    seeds: SeedModel,
) -> tuple[np.ndarray, float, float, int, bool]:
    """The pinocchio backend's solve in one compiled call: a start far from the target (a
    cold solve) begins at the seed library's nearest solution instead (a warm start, the
    command layer's case, is closer than any seed and kept); damped least squares
    (:func:`dls_solve`) from there and, while it has not converged, from each restart seed;
    the best answer (position error first, 1 rad counted as 0.1 m). Returns (q, position
    error, orientation error, iterations in all, whether q is within both tolerances)."""
    w_o = model.orientation_weight
    position_tolerance = model.position_tolerance
    orientation_tolerance = model.orientation_tolerance
    restart_seeds = seeds.restarts
    start = q0
    if seeds.use_library:
        # about the feature distance (position + 0.1 m per rad), without building features
        start_distance = _pose_distance(chain, q0, R, p)
        if start_distance > seeds.distance:
            i, d = _nearest_in_grid(seeds.library, R, p)
            if d < start_distance:
                start = seeds.library.configurations[i]
    best_q, best_ep, best_eo, total = start, np.inf, np.inf, 0
    for k in range(-1, restart_seeds.shape[0]):  # the start, then each restart seed
        q, ep, eo, iters = dls_solve(chain, start if k < 0 else restart_seeds[k], R, p, model)
        total += iters
        if k < 0 or ep + 0.1 * eo < best_ep + 0.1 * best_eo:
            best_q, best_ep, best_eo = q, ep, eo
        if ep < position_tolerance and (w_o == 0 or eo < orientation_tolerance):
            break
    converged = best_ep < position_tolerance and (w_o == 0 or best_eo < orientation_tolerance)
    return best_q, best_ep, best_eo, total, converged


class _PlacoBackend:
    """PlaCo KinematicsSolver for the arm: floating base and gripper masked."""

    def __init__(self, spec: RobotSpec, frame: str, posture: np.ndarray) -> None:
        import placo

        self.robot = placo.RobotWrapper(str(spec.urdf_path), placo.Flags.ignore_collisions)
        self.solver = placo.KinematicsSolver(self.robot)
        self.solver.mask_fbase(True)
        for joint in spec.gripper.joints:
            self.solver.mask_dof(joint)
        self.solver.enable_joint_limits(True)
        self.solver.enable_velocity_limits(True)
        self.frame = frame
        self.task = self.solver.add_frame_task(frame, np.eye(4))
        self.posture = self.solver.add_joints_task()
        self.posture.set_joints(dict(zip(spec.arm_joints, map(float, posture), strict=True)))
        self.configured: tuple[float, float] | None = None
        # Index of each arm joint in PlaCo's configuration vector (after the 7 free-flyer slots).
        self.q_index = np.array(
            [self.robot.get_joint_offset(n) for n in spec.arm_joints], dtype=int
        )

    def solve(self, kin: ArmKinematics, q0: np.ndarray, target: pin.SE3, opt: IKConfig) -> IKResult:
        if self.configured != (opt.orientation_weight, opt.posture_gain):
            self.task.configure(self.frame, "soft", 1.0, max(opt.orientation_weight, 1e-9))
            # The posture must stay far below the frame task: its error is in rad, the frame
            # task's residual must reach 1e-4 m.
            self.posture.configure("posture", "soft", max(opt.posture_gain * 1e-7, 1e-12))
            self.configured = (opt.orientation_weight, opt.posture_gain)
        self.solver.dt = opt.dt
        state_q = self.robot.state.q
        state_q[self.q_index] = np.clip(q0, kin.lower, kin.upper)
        self.robot.state.q = state_q
        self.task.T_world_frame = target.homogeneous
        q = np.clip(q0, kin.lower, kin.upper)
        _, ep, eo = pose_error(kin, q, target, opt.orientation_weight)
        it = 0
        for it in range(1, opt.max_iterations + 1):
            if _converged(ep, eo, opt.orientation_weight, opt):
                it -= 1
                break
            self.robot.update_kinematics()
            self.solver.solve(True)
            q = np.clip(self.robot.state.q[self.q_index], kin.lower, kin.upper)
            _, ep, eo = pose_error(kin, q, target, opt.orientation_weight)
        return IKResult(q.copy(), _status(q, kin, ep, eo, opt), ep, eo, it, "placo")


def solve_ik(
    kin: ArmKinematics,
    q_start: np.ndarray,
    target_position: np.ndarray,
    target_rotation: np.ndarray,
    options: IKConfig = IKConfig(),
) -> IKResult:
    """Joint angles that put ``kin.frame`` at the target pose.

    Args:
        kin: the arm's kinematic model (see :class:`ArmKinematics`).
        q_start: warm start, the 7 current arm joint angles [rad]; clipped into limits.
        target_position: desired frame position in the base frame [m], shape (3,).
        target_rotation: desired frame orientation, a 3x3 rotation matrix in the base frame.
        options: the solver's settings (:class:`~anthro_stack.config.IKConfig`; default: the
            ``[ik]`` section's defaults).

    Returns:
        :class:`IKResult`; ``q`` is finite and within the joint limits for every status.

    Raises:
        ValueError: a non-finite or mis-shaped input (before any solver sees it).
    """
    q0 = _float_array("q_start", q_start, (kin.lower.size,))
    p = _float_array("target_position", target_position, (3,))
    R = _float_array("target_rotation", target_rotation, (3, 3))
    invalid = invalid_input(q0, p, R, 1e-6)  # (one compiled pass over all three)
    if invalid:
        for name, value in (("q_start", q0), ("target_position", p), ("target_rotation", R)):
            check_finite(name, value, value.shape)
        raise ValueError("target_rotation must be a rotation matrix (orthonormal, det +1)")
    if options.backend == "placo":
        return kin._placo.solve(kin, q0, pin.SE3(R, p), options)
    result = _solve_pinocchio(kin, q0, R, p, options)
    if options.backend == "auto" and not result.converged:
        second = kin._placo.solve(kin, q0, pin.SE3(R, p), options)
        if second.position_error < result.position_error:
            return IKResult(
                second.q,
                second.status,
                second.position_error,
                second.orientation_error,
                result.iterations + second.iterations,
                "auto",
            )
    return result
