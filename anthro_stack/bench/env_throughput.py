"""Env throughput: our stack against panda-gym and bare PyBullet, measured in one run.

Random actions, resets included. Reported per env: env steps/s, physics sub-steps/s (both
envs take 20 physics sub-steps per action) and the real-time factor (simulated seconds per
wall-clock second: our sub-step is 1/240 s, panda-gym's 1/500 s), and the overhead of our stack
over bare stepping of our own scene.

Run: ``anthro-stack bench env-throughput``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

SUBSTEPS = 20
#: physics sub-step [s] of each env (ours: the paper's 1/240 s; panda-gym: 1/500 s)
SUBSTEP_S = {"ours": 1.0 / 240.0, "panda": 1.0 / 500.0}


#: env steps before the timed ones (numba loads its cached kernels on their first call)
WARMUP_STEPS = 50


def measure_env(env_id: str, steps: int, **kwargs: Any) -> float:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(WARMUP_STEPS):
        env.step(env.action_space.sample())
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def physics_split(env_id: str, steps: int, **kwargs: Any) -> tuple[float, float]:
    """(physics, everything else) in us per sub-step: a run with PyBullet's ``stepSimulation``
    timed through the pybullet module (how both panda-gym and our scene call it)."""
    from anthro_stack.sim import timed_physics

    with timed_physics() as spent:
        rate = measure_env(env_id, steps, **kwargs)
    total_us = 1e6 / (rate * SUBSTEPS)
    physics_us = 1e6 * spent[0] / (steps * SUBSTEPS)
    return physics_us, total_us - physics_us


def randomization_ratio(profile: Any, steps: int, repeats: int) -> list[float]:
    """Step time under ``profile`` over nominal, ``repeats`` pairs of runs, each pair measured
    back to back (so a machine that changes speed changes both sides of a ratio)."""
    return paired_ratios(
        lambda: measure_env("AnthroPush-v0", steps),
        lambda: measure_env("AnthroPush-v0", steps, randomization=profile),
        repeats,
    )


def paired_ratios(
    ours: Callable[[], float], peer: Callable[[], float], repeats: int
) -> list[float]:
    """``ours() / peer()`` for ``repeats`` pairs of runs, each pair back to back: a machine
    whose speed drifts between runs (seen here: 20 % within minutes) moves both sides of a
    ratio, not one."""
    return [ours() / peer() for _ in range(max(repeats, 1))]


def _summary(ratios: list[float]) -> str:
    return (
        f"{np.median(ratios):.2f}x (median of {len(ratios)} alternated pairs, "
        f"{min(ratios):.2f}-{max(ratios):.2f})"
    )


def measure_bare(steps: int, resend: bool = False) -> float:
    """Our scene (arm + cube) stepped bare, the way panda-gym drives its arm: one set of
    PyBullet position-motor targets per 20 sub-steps (random, within 0.3 rad of the home pose),
    no command layer, no trajectory, no checks. ``resend``: the same targets are sent again
    before every sub-step (what streaming costs PyBullet itself)."""
    from anthro_stack.robot import load_robot
    from anthro_stack.sim import Scene

    rng = np.random.default_rng(0)
    home = np.array([*load_robot().home, 0.005])
    with Scene(with_cube=True) as scene:
        scene.reset_joints(home)
        t0 = time.perf_counter()
        for _ in range(steps):
            q = home + np.r_[rng.uniform(-0.3, 0.3, 7), 0.0]
            scene.set_position_targets(q, position_gain=0.1, velocity_gain=1.0)
            for _ in range(SUBSTEPS):
                if resend:
                    scene.set_position_targets(q, position_gain=0.1, velocity_gain=1.0)
                scene.step()
        return steps * SUBSTEPS / (time.perf_counter() - t0)


def _without_clearance() -> str:
    """The shipped controller without its clearance step (``controllers/experiments/
    no_clearance.toml``)."""
    from anthro_stack.paths import controller_config_path

    return str(controller_config_path("experiments/no_clearance"))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="anthro-stack bench env-throughput",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--steps", type=int, default=1500, help="env steps per measurement")
    parser.add_argument(
        "--repeats",
        type=int,
        default=3,
        help="pairs of runs, alternated, for the ratios (median)",
    )
    parser.add_argument(
        "--randomize",
        default="realistic",
        help="also measure under this perturbation profile, as it is and with position motors "
        "(what the randomization itself costs); '' to skip",
    )
    args = parser.parse_args(argv)
    import anthro_stack.envs  # noqa: F401  (registers the ids)

    rows: list[tuple[str, float, float, float]] = []
    ours = measure_env("AnthroPush-v0", args.steps)
    h = SUBSTEP_S["ours"]
    rows.append(("AnthroPush-v0 (command layer)", ours, ours * SUBSTEPS, ours * SUBSTEPS * h))
    raw = measure_env("AnthroPush-v0", args.steps, raw=True)
    rows.append(("AnthroPush-v0 raw mode", raw, raw * SUBSTEPS, raw * SUBSTEPS * h))
    unclear = measure_env("AnthroPush-v0", args.steps, config_path=_without_clearance())
    rows.append(
        ("  command layer, no clearance", unclear, unclear * SUBSTEPS, unclear * SUBSTEPS * h)
    )
    try:
        import panda_gym  # noqa: F401

        panda = measure_env("PandaPush-v3", args.steps)
        hp = SUBSTEP_S["panda"]
        rows.append(("PandaPush-v3 (panda-gym)", panda, panda * SUBSTEPS, panda * SUBSTEPS * hp))
    except ImportError:
        panda = float("nan")
        print("panda-gym not installed: pip install panda-gym")
    bare = measure_bare(args.steps)
    rows.append(("bare PyBullet, our scene", bare / SUBSTEPS, bare, bare * h))
    resent = measure_bare(args.steps, resend=True)
    rows.append(("  same, targets every sub-step", resent / SUBSTEPS, resent, resent * h))
    print(f"{'env':<32}{'steps/s':>10}{'sub-steps/s':>14}{'real-time x':>14}")
    for name, sps, sub, rtf in rows:
        print(f"{name:<32}{sps:>10.0f}{sub:>14.0f}{rtf:>14.1f}")
    print(f"(the rows: one run each; the ratios below: alternated pairs of runs, {args.repeats})")
    if not np.isnan(panda):
        to_panda = paired_ratios(
            lambda: measure_env("AnthroPush-v0", args.steps),
            lambda: measure_env("PandaPush-v3", args.steps),
            args.repeats,
        )
        print(f"ours / panda-gym (env steps/s): {_summary(to_panda)} (target >= 0.9x)")
    to_bare = paired_ratios(
        lambda: measure_env("AnthroPush-v0", args.steps) * SUBSTEPS,
        lambda: measure_bare(args.steps),
        args.repeats,
    )
    print(f"ours / bare stepping of our scene: {_summary(to_bare)} (target >= 0.5x)")
    print(
        f"ours / panda-gym (real-time factor, simulated s per s, the rows' runs): "
        f"{ours * SUBSTEP_S['ours'] / (panda * SUBSTEP_S['panda']):.2f}x"
    )
    print("per sub-step [us], medians over runs: PyBullet's step timed through the pybullet "
          "module, and everything else (target: physics <= panda-gym's):")  # fmt: skip
    split = [physics_split("AnthroPush-v0", args.steps) for _ in range(max(args.repeats, 1))]
    physics_us, rest_us = np.median(np.array(split), axis=0)
    print(f"  {'AnthroPush-v0':<16} physics {physics_us:6.1f}   everything else {rest_us:6.1f}")
    if not np.isnan(panda):
        panda_split = np.median(
            np.array([physics_split("PandaPush-v3", args.steps) for _ in range(args.repeats)]),
            axis=0,
        )
        print(
            f"  {'PandaPush-v3':<16} physics {panda_split[0]:6.1f}   everything else "
            f"{panda_split[1]:6.1f}"
        )
        # (the target's 12 us is a figure of one machine; this ratio carries across machines)
        print(f"everything else, ours / panda-gym's: {rest_us / panda_split[1]:.2f}x")
    print(
        f"our stack's overhead over bare stepping: {bare / (ours * SUBSTEPS):.2f}x the time; "
        f"whole-arm clearance: {unclear / ours:.2f}x the step time without it (the rows' runs)"
    )
    if args.randomize:
        from anthro_stack.randomization import load_profile

        profile = load_profile(args.randomize)
        machinery = profile.with_factor(
            "motor.model", "position", f"{profile.name}, position motors"
        )
        print(
            f"randomization (step time against nominal AnthroPush-v0; {args.repeats} runs each, "
            "alternated with nominal ones, median and range of the ratio):"
        )
        for p in (machinery, profile):
            ratio = randomization_ratio(p, args.steps, args.repeats)
            print(
                f"  {p.name:<36} step time {np.median(ratio):.2f}x nominal "
                f"({min(ratio):.2f}-{max(ratio):.2f})"
            )
    return 0
