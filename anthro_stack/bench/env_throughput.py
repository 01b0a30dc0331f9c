"""Env throughput: our stack against panda-gym and bare PyBullet, measured in one run.

Random actions, resets included. Reported per env: env steps/s and physics sub-steps/s
(both envs take 20 physics sub-steps per action), and the overhead of our stack over bare
stepping of our own scene.

Run: ``anthro-stack bench env-throughput`` (or ``python bench/env_throughput.py``).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

SUBSTEPS = 20


def measure_env(env_id: str, steps: int, **kwargs: bool) -> float:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def measure_bare(steps: int) -> float:
    """Our scene (arm + cube) stepped bare: no command layer and no motor commands (only the
    guard may command the arm), so the arm settles limp onto the table."""
    from anthro_stack.robot import HOME_ARM
    from anthro_stack.sim import Scene

    with Scene(with_cube=True) as scene:
        scene.reset_joints(np.array([*HOME_ARM, 0.005]))
        t0 = time.perf_counter()
        for _ in range(steps * SUBSTEPS):
            scene.step()
        return steps * SUBSTEPS / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="anthro-stack bench env-throughput",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--steps", type=int, default=1500, help="env steps per measurement")
    args = parser.parse_args(argv)
    import anthro_stack.envs  # noqa: F401  (registers the ids)

    rows: list[tuple[str, float, float]] = []
    ours = measure_env("AnthroPush-v0", args.steps)
    rows.append(("AnthroPush-v0 (command layer)", ours, ours * SUBSTEPS))
    raw = measure_env("AnthroPush-v0", args.steps, raw=True)
    rows.append(("AnthroPush-v0 raw mode", raw, raw * SUBSTEPS))
    try:
        import panda_gym  # noqa: F401

        panda = measure_env("PandaPush-v3", args.steps)
        rows.append(("PandaPush-v3 (panda-gym)", panda, panda * SUBSTEPS))
    except ImportError:
        panda = float("nan")
        print("panda-gym not installed: pip install panda-gym")
    bare = measure_bare(args.steps)
    rows.append(("bare PyBullet, our scene", bare / SUBSTEPS, bare))
    print(f"{'env':<32}{'steps/s':>10}{'sub-steps/s':>14}")
    for name, sps, sub in rows:
        print(f"{name:<32}{sps:>10.0f}{sub:>14.0f}")
    print(f"ours / panda-gym (sub-steps/s): {ours / panda:.2f}x (target >= 1.3x)")
    print(f"our stack's overhead over bare stepping: {bare / (ours * SUBSTEPS):.2f}x the time")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
