"""IK benchmark: our backends against PyBullet's ``calculateInverseKinematics`` on one URDF.

Targets are full poses of ``ee`` from forward kinematics of random in-limit configurations, so
each one is reachable. Cold: every solver starts from the home pose. Warm: it starts from a
configuration whose hand is within 2 cm of the target (the command layer's case). Success means
a final position error below 1 mm; limit violations count answers outside the URDF's ranges.

Clearance (:mod:`anthro_stack.control.clearance`, the command layer's step after the IK): of
the warm answers for targets with the hand above the workspace floor, those with a point of the
arm below the table are projected clear; reported are how many needed it, how many came out
clear and inside the joint bounds, the time of the whole clearance-constrained step, and its QP
solved by our compiled least-distance solver against OSQP on the same problems.

Run: ``anthro-stack bench ik [--robot NAME]``; any robot of
``controllers/robots/``, PyBullet's IK on the same URDF (:class:`~anthro_stack.sim.bare.BareArm`).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from tqdm import tqdm

from anthro_stack.command import start_pose
from anthro_stack.config import IKConfig, load_controller_config
from anthro_stack.control.clearance import Clearance
from anthro_stack.control.clearance_qp import solve_qp
from anthro_stack.control.ik import ArmKinematics, quaternion_xyzw, solve_ik
from anthro_stack.robot import DEFAULT_ROBOT, load_robot, robot_names
from anthro_stack.sim.bare import BareArm


@dataclass
class Row:
    method: str
    start: str
    times_us: list[float]
    errors: list[float]
    violations: int = 0

    def line(self) -> str:
        t = np.array(self.times_us)
        e = np.array(self.errors)
        return (
            f"{self.method:<22}{self.start:<6}{np.median(t):>9.1f}{np.percentile(t, 95):>9.1f}"
            f"{100 * np.mean(e < 1e-3):>9.1f}{1e3 * np.median(e):>11.3f}{self.violations:>8d}"
        )


#: the settings of the benchmark's rows of our IK: the ``[ik]`` defaults with more iterations
#: and restarts than the command layer's (its cold starts begin far from the target)
BENCH_IK = dataclasses.replace(IKConfig(), max_iterations=40, max_restarts=6)

HEADER = (
    f"{'method':<22}{'start':<6}{'med µs':>9}{'p95 µs':>9}{'succ %':>9}"
    f"{'med err mm':>11}{'viol':>8}"
)


def make_targets(
    kin: ArmKinematics, n: int, rng: np.random.Generator
) -> list[tuple[np.ndarray, Any, np.ndarray]]:
    """n (q_true, T_target, q_warm) triples; q_warm's hand is within 2 cm of the target."""
    out: list[tuple[np.ndarray, Any, np.ndarray]] = []
    while len(out) < n:
        q = kin.lower + (kin.upper - kin.lower) * rng.random(kin.lower.size)
        T = kin.frame_pose(q)
        for _ in range(20):
            q_warm = np.clip(q + rng.normal(0.0, 0.03, q.size), kin.lower, kin.upper)
            if np.linalg.norm(kin.frame_pose(q_warm).translation - T.translation) <= 0.02:
                out.append((q, T, q_warm))
                break
    return out


def run(n: int = 500, seed: int = 0, robot: str = DEFAULT_ROBOT) -> list[Row]:
    spec = load_robot(robot)
    kin = ArmKinematics(robot=spec)
    rng = np.random.default_rng(seed)
    targets = make_targets(kin, n, rng)
    home = np.array(spec.home)
    rows: list[Row] = []
    for start in ("cold", "warm"):
        for backend in ("auto", "pinocchio", "placo"):
            opt = dataclasses.replace(BENCH_IK, backend=backend)
            row = Row(f"ours:{backend}", start, [], [])
            for _, T, q_warm in tqdm(targets, desc=f"{backend} {start}", leave=False):
                q0 = home if start == "cold" else q_warm
                t0 = time.perf_counter()
                r = solve_ik(kin, q0, T.translation, T.rotation, opt)
                row.times_us.append(1e6 * (time.perf_counter() - t0))
                row.errors.append(
                    float(np.linalg.norm(kin.frame_pose(r.q).translation - T.translation))
                )
                row.violations += int(np.any((r.q < kin.lower - 1e-9) | (r.q > kin.upper + 1e-9)))
            rows.append(row)
        with BareArm(spec) as bare:
            settings: tuple[tuple[str, int | None, float | None], ...] = (
                ("pybullet:default", None, None),
                ("pybullet:100it/1e-5", 100, 1e-5),
            )
            for label, max_iterations, threshold in settings:
                row = Row(label, start, [], [])
                for _, T, q_warm in tqdm(targets, desc=f"{label} {start}", leave=False):
                    q0 = home if start == "cold" else q_warm
                    bare.set_arm(q0)
                    quat = quaternion_xyzw(T.rotation)
                    t0 = time.perf_counter()
                    q = bare.ik(T.translation, quat, max_iterations, threshold)
                    row.times_us.append(1e6 * (time.perf_counter() - t0))
                    row.errors.append(
                        float(np.linalg.norm(kin.frame_pose(q).translation - T.translation))
                    )
                    row.violations += int(np.any((q < kin.lower - 1e-9) | (q > kin.upper + 1e-9)))
                rows.append(row)
    return rows


@dataclass
class ClearanceRow:
    targets: int  # warm targets with the hand above the workspace floor
    projected: int  # answers with a point below the table
    clear: int  # of those, clear after the step and inside the joint bounds
    step_us: list[float]  # the whole clearance-constrained step (all QP iterations)
    qp_us: list[float]  # our QP on the first iteration's problem
    osqp_us: list[float]  # OSQP on the same problem

    def lines(self) -> list[str]:
        if not self.projected:
            return [f"clearance: {self.targets} targets, none needed the clearance step"]
        step, ours, peer = (np.array(x) for x in (self.step_us, self.qp_us, self.osqp_us))
        return [
            f"clearance: {self.projected} of {self.targets} warm answers had a point below the "
            f"table; {self.clear} clear after the step, inside the joint bounds",
            f"clearance step: median {np.median(step):.1f} us, p95 {np.percentile(step, 95):.1f} "
            f"us; its QP median {np.median(ours):.1f} us vs OSQP {np.median(peer):.1f} us "
            f"({np.median(peer) / np.median(ours):.2f}x faster)",
        ]


def run_clearance(n: int = 500, seed: int = 0, robot: str = DEFAULT_ROBOT) -> ClearanceRow:
    """The clearance step on warm IK answers of ``robot`` (see the module docstring)."""
    import osqp
    import scipy.sparse as sp

    config = load_controller_config(robot=robot)
    kin = ArmKinematics(robot=config.robot)
    clearance = Clearance(kin, config.clearance)
    weights = np.r_[np.ones(3), config.ik.orientation_weight * np.ones(3)][:, None]
    opt = config.ik
    rng = np.random.default_rng(seed + 1)
    floor_z = config.workspace.lower[2]
    row = ClearanceRow(0, 0, 0, [], [], [])
    hand = float(start_pose(config, hand_closed=True)[-1])  # the gripper closed
    while row.targets < n:
        ((_, T, q_warm),) = make_targets(kin, 1, rng)
        if T.translation[2] < floor_z:
            continue
        row.targets += 1
        q = solve_ik(kin, q_warm, T.translation, T.rotation, opt).q
        if clearance.min_height(q, hand) >= clearance.floor - config.clearance.tolerance:
            continue
        row.projected += 1
        J = kin.chain.jacobian(q) * weights
        t0 = time.perf_counter()
        q2, ok = clearance.project(q, hand, J, kin.lower, kin.upper)
        row.step_us.append(1e6 * (time.perf_counter() - t0))
        inside = bool(np.all(q2 >= kin.lower - 1e-12) and np.all(q2 <= kin.upper + 1e-12))
        row.clear += int(ok and inside)
        # the first iteration's QP, as project builds it
        n_arm = len(config.robot.arm_joints)
        H = J.T @ J + config.clearance.regularization * np.eye(n_arm)
        A, b = clearance.qp(q, hand, H, kin.lower, kin.upper)
        g = np.zeros(n_arm)
        t0 = time.perf_counter()
        solve_qp(H, g, A, b)
        row.qp_us.append(1e6 * (time.perf_counter() - t0))
        P, Asp = sp.csc_matrix(np.triu(H)), sp.csc_matrix(A)
        t0 = time.perf_counter()
        solver = osqp.OSQP()  # the row count changes between problems: a fresh setup
        solver.setup(P, g, Asp, b, np.full(b.size, np.inf), verbose=False, polishing=False)
        solver.solve()
        row.osqp_us.append(1e6 * (time.perf_counter() - t0))
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="anthro-stack bench ik",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--targets", type=int, default=500, help="number of random targets")
    parser.add_argument("--seed", type=int, default=0, help="seed of the target generator")
    parser.add_argument(
        "--robot", default=DEFAULT_ROBOT, choices=robot_names(), help="controllers/robots/NAME"
    )
    args = parser.parse_args(argv)
    if args.targets < 1:
        parser.error("--targets must be >= 1")
    rows = run(args.targets, args.seed, args.robot)
    spec = load_robot(args.robot)
    print(
        f"IK benchmark, {args.robot}: {args.targets} random reachable {spec.ee_frame} poses "
        f"(seed {args.seed}), success = position error < 1 mm"
    )
    print(HEADER)
    for row in rows:
        print(row.line())
    for start in ("cold", "warm"):
        ours = next(r for r in rows if r.method == "ours:auto" and r.start == start)
        peer = next(r for r in rows if r.method == "pybullet:default" and r.start == start)
        ratio = np.median(peer.times_us) / np.median(ours.times_us)
        print(
            f"{start}: ours:auto median time is {ratio:.2f}x PyBullet default's speed "
            f"(>1 = faster); success {100 * np.mean(np.array(ours.errors) < 1e-3):.1f} % vs "
            f"{100 * np.mean(np.array(peer.errors) < 1e-3):.1f} %"
        )
    for line in run_clearance(args.targets, args.seed, args.robot).lines():
        print(line)
    return 0
