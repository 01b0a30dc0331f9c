"""Contact audit: what the joints *measure* under adversarial but legal action streams.

The command layer keeps every commanded stream inside the limits; this audit checks what
PyBullet's arm really does when the hand meets the table or the cube. For each env and each of
20 action streams (alternating +-1, uniform random, constant, sudden reversals, random salted
with NaN and +-inf, random with a block of 30 all-NaN steps) it runs one episode and reads the
joint states after every command the guard writes (one per physics sub-step when the control
rate equals the physics rate: every tick the motors get). Reported per stream: the worst
measured joint speed as a multiple of the configured velocity limit (the robot file's
``[limits]``) and of the URDF limit, for all joints and for the arm joints alone, the
worst position beyond the URDF limits [rad, m], the lowest point of the arm's clearance model
(:mod:`anthro_stack.control.clearance`) above the table in the commanded and in the measured
stream [m], and the statuses the command layer reported.

Run: ``anthro-stack bench contact-audit [--envs push,pick_and_place] [--streams 20]``.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from anthro_stack.config import MAX_EPISODE_STEPS
from anthro_stack.control.clearance import Clearance
from anthro_stack.robot import DEFAULT_ROBOT, robot_names

STEPS = MAX_EPISODE_STEPS
#: the all-NaN block of the "nan-block" streams [steps]
NAN_BLOCK = 30


def action_streams(n: int, steps: int = STEPS) -> Iterator[tuple[str, np.ndarray]]:
    """``n`` named adversarial streams of ``steps`` actions in [-1, 1]^4, some salted with
    non-finite values (deterministic)."""
    kinds = ("alternating", "random", "constant", "reversal", "salted", "nan-block")
    for i in range(n):
        kind = kinds[i % len(kinds)]
        rng = np.random.default_rng(1000 + i)
        sign = rng.choice([-1.0, 1.0], size=4)
        if kind == "alternating":
            flip = np.where(np.arange(steps) % 2 == 0, 1.0, -1.0)[:, None]
            a = flip * sign
        elif kind == "random":
            a = rng.uniform(-1.0, 1.0, size=(steps, 4))
        elif kind == "constant":
            a = np.tile(sign, (steps, 1))
        elif kind == "salted":  # a tenth of the entries NaN, +inf or -inf
            a = rng.uniform(-1.0, 1.0, size=(steps, 4))
            bad = rng.random((steps, 4)) < 0.1
            a[bad] = rng.choice([np.nan, np.inf, -np.inf], size=int(bad.sum()))
        elif kind == "nan-block":
            a = rng.uniform(-1.0, 1.0, size=(steps, 4))
            a[steps // 5 : steps // 5 + NAN_BLOCK] = np.nan  # from a fifth of the episode
        else:  # full speed one way, then the other, every 5-15 steps
            a = np.empty((steps, 4))
            t = 0
            s = sign.copy()
            while t < steps:
                k = int(rng.integers(5, 16))
                a[t : t + k] = s
                s = -s
                t += k
        yield f"{kind}-{i}", a


@dataclass(frozen=True)
class StreamResult:
    env: str
    stream: str
    velocity_ratio: float  # max |qd| / configured limit, over joints and sub-steps
    velocity_ratio_urdf: float  # the same against the URDF limit
    velocity_ratio_arm: float  # max over the 7 arm joints only, against the configured limit
    worst_joint: str
    position_excess: float  # max distance beyond the URDF limits [rad or m]
    clearance_commanded: float  # lowest clearance point over the commanded stream [m]
    clearance_measured: float  # ... over the measured joint states [m]
    statuses: tuple[str, ...]
    exceptions: int


def audit_stream(
    task: str, name: str, actions: np.ndarray, seed: int, clearance: Clearance
) -> StreamResult:
    """One episode of ``actions`` on ``task``'s env of the clearance model's robot; joint
    states read after every sub-step. ``clearance``: the model the heights are measured with
    (:func:`clearance_model`; shared across streams)."""
    import gymnasium as gym

    import anthro_stack.envs  # noqa: F401  (registers the env ids)
    from anthro_stack.envs import ENV_IDS
    from anthro_stack.robot import joint_table
    from anthro_stack.types import JointCommand

    robot = clearance.robot
    env = gym.make(ENV_IDS[task], robot=robot.name)
    core = env.unwrapped
    model, joints = joint_table(robot), robot.commanded
    lower, upper = model.lower(joints), model.upper(joints)
    v_urdf = model.max_velocity(joints)
    v_cfg = np.array(core.config.max_velocity)  # type: ignore[attr-defined]
    target = core.target  # type: ignore[attr-defined]
    table = clearance.config.table_height
    peak_v = np.zeros(len(joints))
    peak_excess = [0.0]
    lowest = [np.inf, np.inf]
    write = target.write

    def write_and_measure(command: JointCommand) -> None:
        write(command)
        q, qd = target.scene.joint_states()
        np.maximum(peak_v, np.abs(qd), out=peak_v)
        excess = max(float(np.max(lower - q)), float(np.max(q - upper)), 0.0)
        peak_excess[0] = max(peak_excess[0], excess)
        for k, x in enumerate((command.position, q)):
            lowest[k] = min(lowest[k], clearance.min_height(x[:-1], x[-1]) - table)

    target.write = write_and_measure
    statuses: set[str] = set()
    exceptions = 0
    env.reset(seed=seed)
    for a in actions:
        try:
            _, _, _, _, info = env.step(a)
            statuses.add(info["status"])
        except Exception:  # counted: the audit's point is that there are none
            exceptions += 1
    env.close()
    v = peak_v
    worst = int(np.argmax(v / v_cfg))
    return StreamResult(
        env=task,
        stream=name,
        velocity_ratio=float(np.max(v / v_cfg)),
        velocity_ratio_urdf=float(np.max(v / v_urdf)),
        velocity_ratio_arm=float(np.max(v[:-1] / v_cfg[:-1])),
        worst_joint=joints[worst],
        position_excess=peak_excess[0],
        clearance_commanded=lowest[0],
        clearance_measured=lowest[1],
        statuses=tuple(sorted(statuses)),
        exceptions=exceptions,
    )


def clearance_model(robot: str) -> Clearance:
    """``robot``'s clearance model as the audit measures heights with it: the URDF's shapes
    (hand_free=False: no free-hand margin), so the reported clearance is the geometry that is
    there, not the grown model pick-and-place plans with."""
    from anthro_stack.config import load_controller_config
    from anthro_stack.control.ik import ArmKinematics

    cfg = load_controller_config(robot=robot)
    return Clearance(ArmKinematics(robot=cfg.robot), cfg.clearance)


def run_audit(
    tasks: tuple[str, ...] = ("push", "pick_and_place"),
    n_streams: int = 20,
    progress: bool = True,
    robot: str = DEFAULT_ROBOT,
) -> list[StreamResult]:
    jobs = [(t, name, a) for t in tasks for name, a in action_streams(n_streams)]
    clearance = clearance_model(robot)
    return [
        audit_stream(t, name, a, seed=7_000_000 + i, clearance=clearance)
        for i, (t, name, a) in enumerate(tqdm(jobs, "contact audit", disable=not progress))
    ]


def format_results(results: list[StreamResult]) -> str:
    lines = [
        f"{'env':15s} {'stream':15s} {'v/limit':>8s} {'v/urdf':>7s} {'arm':>5s} "
        f"{'worst joint':18s} {'beyond urdf':>11s} {'clear cmd':>9s} {'meas':>7s}  statuses"
    ]
    for r in results:
        lines.append(
            f"{r.env:15s} {r.stream:15s} {r.velocity_ratio:8.2f} {r.velocity_ratio_urdf:7.2f} "
            f"{r.velocity_ratio_arm:5.2f} {r.worst_joint:18s} {r.position_excess:11.4f} "
            f"{r.clearance_commanded:9.4f} {r.clearance_measured:7.4f}  {','.join(r.statuses)}"
            + (f"  EXCEPTIONS {r.exceptions}" if r.exceptions else "")
        )
    for env in sorted({r.env for r in results}):
        rs = [r for r in results if r.env == env]
        lines.append(
            f"{env}: worst v/limit {max(r.velocity_ratio for r in rs):.2f} "
            f"(v/urdf {max(r.velocity_ratio_urdf for r in rs):.2f}; arm joints alone "
            f"{max(r.velocity_ratio_arm for r in rs):.2f}), worst position beyond the "
            f"URDF limits {max(r.position_excess for r in rs):.4f}, lowest clearance point "
            f"{min(r.clearance_commanded for r in rs):.4f} m commanded / "
            f"{min(r.clearance_measured for r in rs):.4f} m measured, exceptions "
            f"{sum(r.exceptions for r in rs)} in {len(rs)} streams x {STEPS} steps"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="anthro-stack bench contact-audit", description=__doc__)
    ap.add_argument("--envs", default="push,pick_and_place", help="comma-separated tasks")
    ap.add_argument("--streams", type=int, default=20, help="action streams per env")
    ap.add_argument(
        "--robot", default=DEFAULT_ROBOT, choices=robot_names(), help="controllers/robots"
    )
    args = ap.parse_args(argv)
    if args.streams < 1:
        raise SystemExit(f"--streams must be >= 1, got {args.streams}")
    results = run_audit(tuple(args.envs.split(",")), args.streams, robot=args.robot)
    print(format_results(results))
    return 0
