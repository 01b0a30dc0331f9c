"""The paper's Fig. 4, made quantitative: the raw IK path against the motor-safe command layer.

Both runs start from the home pose and follow the same deterministic goal-seeking policy
(action = goal - measured hand position, clipped at the paper's +-0.5 m) to the same hand goals;
(a) sends each IK solution straight to PyBullet's position motors (the paper's path, the env's
raw mode), (b) goes through Ruckig and the safety guard. From PyBullet's measured joint states
it reports peak joint velocity, acceleration and jerk (finite differences at 240 Hz) against the
configured limits and the time until the hand is within 1 cm of each goal, and it plots hand
position over time (docs/fig4_command_layer.png). It also times the layer's pieces on a
kinematic target (no physics): one control tick (Ruckig + guard) and one policy action
(clip + envelope + IK).

Run: ``anthro-stack bench command-layer``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from anthro_stack.command import CommandLayer
from anthro_stack.config import load_controller_config
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.sim import Scene
from anthro_stack.targets.kinematic import KinematicTarget
from anthro_stack.targets.pybullet import PyBulletTarget

GOALS = (np.array([0.42, -0.20, 0.05]), np.array([0.28, 0.02, 0.20]), np.array([0.36, -0.10, 0.03]))
STEPS_PER_GOAL = 24  # 2 s at 12 Hz


def run_episode(raw: bool, kin: ArmKinematics, clip: float = 0.5) -> dict[str, np.ndarray]:
    cfg = load_controller_config()
    with Scene(robot=cfg.robot) as scene:
        scene.reset_joints(np.array([*cfg.robot.home, 0.04]))
        target = PyBulletTarget(scene)
        layer = CommandLayer(target, cfg, kin=kin, clip_limit=clip, raw=raw, action_mode="clip")
        layer.start()
        t, hand, q, v, goal_of_tick = [], [], [], [], []
        for gi, goal in enumerate(GOALS):
            for _ in range(STEPS_PER_GOAL):
                p = layer.hand_position(target.read_state().position)
                layer.act(np.r_[goal - p, 0.0])
                for _ in range(cfg.rates.ticks_per_action):
                    layer.tick()
                    state = target.read_state()
                    t.append(state.timestamp)
                    q.append(state.position)
                    v.append(state.velocity)
                    hand.append(layer.hand_position(state.position))
                    goal_of_tick.append(gi)
        return {
            "t": np.array(t),
            "hand": np.array(hand),
            "q": np.array(q),
            "v": np.array(v),
            "goal": np.array(goal_of_tick),
        }


def peaks(run: dict[str, np.ndarray], dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    v = run["v"][:, :7]
    a = np.diff(v, axis=0) / dt
    j = np.diff(a, axis=0) / dt
    return np.abs(v).max(axis=0), np.abs(a).max(axis=0), np.abs(j).max(axis=0)


def reach_times(run: dict[str, np.ndarray], dt: float) -> list[float]:
    out = []
    for gi, goal in enumerate(GOALS):
        idx = np.flatnonzero(run["goal"] == gi)
        d = np.linalg.norm(run["hand"][idx] - goal, axis=1)
        hit = np.flatnonzero(d < 0.01)
        out.append(float(hit[0] + 1) * dt if hit.size else float("nan"))
    return out


def time_layer(kin: ArmKinematics, n_actions: int = 200) -> tuple[np.ndarray, np.ndarray]:
    cfg = load_controller_config()
    dt = 1.0 / cfg.rates.control
    target = KinematicTarget(np.array([*cfg.robot.home, 0.04]), dt)
    layer = CommandLayer(target, cfg, kin=kin, clip_limit=0.5, action_mode="clip")
    layer.start()
    rng = np.random.default_rng(0)
    ticks, acts = [], []
    for _ in range(n_actions):
        a = rng.uniform(-0.03, 0.03, 4)
        t0 = time.perf_counter()
        layer.act(a)
        acts.append(time.perf_counter() - t0)
        for _ in range(cfg.rates.ticks_per_action):
            t0 = time.perf_counter()
            layer.tick()
            ticks.append(time.perf_counter() - t0)
    return np.array(ticks) * 1e6, np.array(acts) * 1e6


def plot(
    raw: dict[str, np.ndarray], safe: dict[str, np.ndarray], limits: np.ndarray, path: Path
) -> None:
    from anthro_stack.plots import pyplot, save_figure

    plt = pyplot()

    dt = 1.0 / 240.0
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    for k, label in enumerate("xyz"):
        axes[0, 0].plot(
            raw["t"], raw["hand"][:, k], color=f"C{k}", lw=1.0, ls="--", label=f"{label} raw IK"
        )
        axes[0, 0].plot(
            safe["t"], safe["hand"][:, k], color=f"C{k}", lw=1.8, label=f"{label} command layer"
        )
    axes[0, 0].set_ylabel("hand position [m]")
    axes[0, 0].legend(fontsize=7, ncol=2)
    axes[0, 0].set_title("hand position (clip +-0.5 m), goals switch every 2 s")
    for ax, run, name in ((axes[0, 1], raw, "raw IK"), (axes[1, 1], safe, "command layer")):
        a = np.diff(run["v"][:, :7], axis=0) / dt
        ax.plot(run["t"][1:], a / limits[None, :], lw=0.8)
        ax.axhline(1, color="k", ls=":")
        ax.axhline(-1, color="k", ls=":")
        ax.set_ylabel("joint acc. / limit")
        ax.set_title(f"{name}: joint accelerations (dotted: configured limit)")
    axes[1, 0].plot(raw["t"], np.abs(raw["v"][:, :7]).max(axis=1), label="raw IK", lw=1)
    axes[1, 0].plot(safe["t"], np.abs(safe["v"][:, :7]).max(axis=1), label="command layer", lw=1.5)
    axes[1, 0].set_ylabel("max |joint velocity| [rad/s]")
    axes[1, 0].legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    save_figure(fig, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="anthro-stack bench command-layer",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--plot",
        type=Path,
        default=Path("docs/fig4_command_layer.png"),
        help="where to save the Fig. 4 plot",
    )
    args = parser.parse_args(argv)
    cfg = load_controller_config()
    kin = ArmKinematics(robot=cfg.robot)
    dt = 1.0 / cfg.rates.physics
    raw = run_episode(True, kin)
    safe = run_episode(False, kin)
    lim_v = np.array(cfg.max_velocity[:-1])
    lim_a = np.array(cfg.max_acceleration[:-1])
    lim_j = np.array(cfg.max_jerk[:-1])
    print("Fig. 4 comparison: same goal-seeking policy, clip +-0.5 m, measured PyBullet states")
    print(
        f"{'':<16}{'peak v/limit':>14}{'peak a/limit':>14}{'peak j/limit':>14}"
        f"{'over limit':>12}   reach times [s]"
    )
    for name, run in (("raw IK (paper)", raw), ("command layer", safe)):
        pv, pa, pj = peaks(run, dt)
        over = int(np.sum(pv > lim_v) + np.sum(pa > lim_a) + np.sum(pj > lim_j))
        times = " ".join(f"{x:.2f}" for x in reach_times(run, dt))
        print(
            f"{name:<16}{(pv / lim_v).max():>14.2f}{(pa / lim_a).max():>14.2f}"
            f"{(pj / lim_j).max():>14.2f}{over:>9d}/21   {times}"
        )
    print(
        f"limits: v {lim_v.min():.1f}-{lim_v.max():.1f} rad/s, a {lim_a.min():.1f}-"
        f"{lim_a.max():.1f} rad/s^2, j {lim_j.min():.0f}-{lim_j.max():.0f} rad/s^3 "
        "(measured peaks include PyBullet's tracking; the written commands stay within them)"
    )
    plot(raw, safe, lim_a, args.plot)
    print(f"plot: {args.plot}")
    ticks, acts = time_layer(kin)
    print(
        f"tick (Ruckig + guard): median {np.median(ticks):.0f} us, p99 "
        f"{np.percentile(ticks, 99):.0f} us; action (clip + envelope + IK): median "
        f"{np.median(acts):.0f} us, p99 {np.percentile(acts, 99):.0f} us"
    )
    per_tick_1khz = np.median(ticks) + np.median(acts) / (1000.0 / cfg.rates.policy)
    print(
        f"amortized per tick at 1 kHz control / {cfg.rates.policy:.0f} Hz policy: "
        f"{per_tick_1khz:.0f} us (target <= 250 us)"
    )
    return 0
