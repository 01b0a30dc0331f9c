"""``anthro-stack``: parses arguments, then calls one function per subcommand.

Imports of heavy modules (pybullet, torch, can) happen inside the subcommand that needs them, so
``anthro-stack --help`` is instant. Nothing imports this module.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path


def cmd_model(args: argparse.Namespace) -> int:
    from anthro_stack.robot import format_joint_table, load_arm_model

    print(format_joint_table(load_arm_model()))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    import importlib

    module = importlib.import_module(f"anthro_stack.bench.{BENCHES[args.name]}")
    return int(module.main(args.rest))


def cmd_demo(args: argparse.Namespace) -> int:
    """The README's main job (until the deployment CLI lands: the IK benchmark)."""
    from anthro_stack.bench import ik

    return ik.main(["--targets", str(args.targets)])


def cmd_collect_expert(args: argparse.Namespace) -> int:
    from anthro_stack.envs.dataset import collect_expert

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    kept, attempted = collect_expert(args.task, args.episodes, Path(args.out), seed=args.seed)
    print(
        f"{args.task}: kept {kept} successful episodes of {attempted} "
        f"({100 * kept / attempted:.1f} % expert success), seeds {args.seed}..."
        f"{args.seed + attempted - 1}, dataset under {args.out}"
    )
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    import gymnasium as gym

    from anthro_stack.envs import ENV_IDS
    from anthro_stack.envs.dataset import load_expert_episodes
    from anthro_stack.rl.config import load_train_config
    from anthro_stack.rl.train import Demonstrations, train

    cfg = load_train_config(Path(args.config))
    if args.epochs is not None:
        import dataclasses

        cfg = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, epochs=args.epochs))
    demos = None
    if cfg.demo.mode != "none":
        e = load_expert_episodes(cfg.task, Path(args.datasets))
        demos = Demonstrations(e.observation, e.achieved_goal, e.desired_goal, e.action)
    out = Path(args.out)
    if out.exists() and (out / "checkpoint.pt").exists() and not args.resume:
        raise ValueError(f"{out} already holds a run; pass --resume to continue it")
    rows = train(
        cfg, lambda: gym.make(ENV_IDS[cfg.task]), out, args.seed, demos, resume=args.resume
    )
    if rows:
        print(f"last epoch {int(rows[-1]['epoch'])}: eval success {rows[-1]['success_rate']:.2f}")
    return 0


BENCHES = {"ik": "ik", "command-layer": "command_layer", "env-throughput": "env_throughput"}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="anthro-stack",
        description="Sim-to-real control stack for a 7-DOF anthropomorphic arm.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("model", help="print the arm's joint table read from the URDF")
    p.set_defaults(func=cmd_model)

    p = sub.add_parser("bench", help="run a benchmark (prints ratios against a peer)")
    p.add_argument("name", choices=sorted(BENCHES), help="which benchmark")
    p.add_argument("rest", nargs=argparse.REMAINDER, help="arguments for the benchmark")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("collect-expert", help="record successful scripted-expert episodes (Minari)")
    p.add_argument("--task", choices=["push", "pick_and_place"], default="push")
    p.add_argument("--episodes", type=int, default=1000, help="successful episodes to keep")
    p.add_argument("--seed", type=int, default=0, help="first reset seed")
    p.add_argument("--out", default="datasets", help="dataset root folder (Minari layout)")
    p.set_defaults(func=cmd_collect_expert)

    p = sub.add_parser("train", help="train DDPG + HER on a task from a preset TOML")
    p.add_argument(
        "--config", required=True, help="preset, e.g. controllers/training/push_tuned.toml"
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="run folder (runs/...)")
    p.add_argument("--epochs", type=int, default=None, help="override loop.epochs")
    p.add_argument("--resume", action="store_true", help="continue the run in --out")
    p.add_argument("--datasets", default="datasets", help="expert dataset root")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("demo", help="the main job of the README's first command")
    p.add_argument("--targets", type=int, default=500, help="IK benchmark targets")
    p.set_defaults(func=cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except (FileNotFoundError, ValueError) as exc:
        print(f"anthro-stack {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
