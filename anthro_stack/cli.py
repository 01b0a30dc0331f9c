"""``anthro-stack``: parses arguments, then calls one function per subcommand (those of
:mod:`anthro_stack.cli_commands`).

Imports of heavy modules (pybullet, torch, can) happen inside the subcommand that needs them, so
``anthro-stack --help`` is instant. Nothing imports this module.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence

from anthro_stack.cli_commands import (
    BENCHES,
    cmd_analyze,
    cmd_bench,
    cmd_claims,
    cmd_collect_expert,
    cmd_compile,
    cmd_deploy,
    cmd_eval,
    cmd_export,
    cmd_info,
    cmd_model,
    cmd_package,
    cmd_plot,
    cmd_robustness,
    cmd_sweep,
    cmd_train,
    cmd_view,
)
from anthro_stack.robot import DEFAULT_ROBOT, robot_names

RANDOMIZE_HELP = (
    "perturbation profile: a name in controllers/randomization (nominal, realistic, harsh) or a "
    "TOML path"
)


def add_view_options(p: argparse.ArgumentParser) -> None:
    """``--view``, ``--view-port`` and ``--record`` (deploy and eval)."""
    p.add_argument(
        "--view", action="store_true",
        help="a live 3D view of every step on localhost while the run goes (docs/viewer.md)",
    )  # fmt: skip
    p.add_argument("--view-port", type=int, default=8080, help="its port (0: any free one)")
    p.add_argument(
        "--record", default=None, metavar="FILE.npz",
        help="every step's view and written commands to a file (`anthro-stack view FILE`)",
    )  # fmt: skip


def add_robot_option(p: argparse.ArgumentParser, default: str | None) -> None:
    """``--robot NAME`` (a file in ``controllers/robots``); ``default`` None: a policy's own
    robot (the scripted expert's: ``anthro_arm``)."""
    help_ = "a robot in controllers/robots (" + ", ".join(robot_names()) + "); default: "
    help_ += default if default is not None else "the policy's (the expert: anthro_arm)"
    p.add_argument("--robot", default=default, choices=robot_names(), help=help_)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="anthro-stack",
        description="Sim-to-real control stack for robot arms (controllers/robots).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("model", help="a robot file checked whole, and its URDF's joint table")
    p.add_argument(
        "--robot", default=DEFAULT_ROBOT, metavar="NAME|FILE.toml",
        help="a robot in controllers/robots, or a robot file being written (docs/robots.md)",
    )  # fmt: skip
    p.set_defaults(func=cmd_model)

    p = sub.add_parser("compile", help="compile the control kernels now (make venv runs it)")
    p.set_defaults(func=cmd_compile)

    p = sub.add_parser("bench", help="run a benchmark (prints ratios against a peer)")
    p.add_argument("name", choices=sorted(BENCHES), help="which benchmark")
    p.add_argument("rest", nargs=argparse.REMAINDER, help="arguments for the benchmark")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("collect-expert", help="record successful scripted-expert episodes (Minari)")
    p.add_argument("--task", choices=["push", "pick_and_place"], default="push")
    p.add_argument("--episodes", type=int, default=1000, help="successful episodes to keep")
    p.add_argument("--seed", type=int, default=0, help="first reset seed")
    p.add_argument("--out", default="datasets", help="dataset root folder (Minari layout)")
    p.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count() or 1,
        help="episode processes side by side (default: one per core; same dataset as 1)",
    )
    p.add_argument(
        "--command-state",
        action="store_true",
        help="observations with the command layer's state (for presets with command_state)",
    )
    p.add_argument(
        "--randomize",
        default="nominal",
        help="record under this perturbation profile (a name in controllers/randomization; "
        "a dataset of its own, for presets with demo.recorded_profile)",
    )
    add_robot_option(p, DEFAULT_ROBOT)
    p.set_defaults(func=cmd_collect_expert)

    p = sub.add_parser("train", help="train DDPG + HER on a task from a preset TOML")
    p.add_argument(
        "--config", required=True, help="preset, e.g. controllers/training/push_awr_anchored.toml"
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="run folder (runs/...)")
    p.add_argument("--epochs", type=int, default=None, help="override loop.epochs")
    p.add_argument(
        "--collector",
        choices=("serial", "process", "ray"),
        default=None,
        help="override loop.collector (process: episodes in a second process during updates; "
        "ray: each cycle's episodes on the rollout workers' Ray actors)",
    )
    p.add_argument(
        "--rollout-workers",
        type=int,
        default=None,
        help="HER's parallel workers as Ray actors: each collects loop.episodes_per_update "
        "episodes a cycle, each gradient step averages one mini-batch per worker "
        "(loop.rollout_workers; sets --collector ray)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="the Ray cluster for --rollout-workers (loop.ray_address; default: a private "
        "local instance)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="override loop.workers (the process collector's worker processes; 2 keeps both "
        "cores stepping during updates; the same run for any count)",
    )
    p.add_argument(
        "--precision",
        choices=("fp32", "bf16", "auto"),
        default=None,
        help="override ddpg.precision (bf16: gradient steps under bf16 autocast; auto: bf16 "
        "where the CPU has bf16 matrix units)",
    )
    p.add_argument("--resume", action="store_true", help="continue the run in --out")
    p.add_argument("--datasets", default="datasets", help="expert dataset root")
    add_robot_option(p, None)
    p.set_defaults(func=cmd_train)

    p = sub.add_parser(
        "analyze", help="where and why a run's policy fails: regions, outcomes, critic scale"
    )
    p.add_argument("--run", required=True, help="training run folder (with checkpoint.pt)")
    p.add_argument("--episodes", type=int, default=50)
    p.add_argument("--seed", type=int, default=1_000_000, help="first evaluation seed")
    p.add_argument(
        "--clip-limit",
        type=float,
        default=None,
        help="run the policy at this clip limit instead of its schedule's at the checkpoint "
        "(what the limit alone does)",
    )
    p.add_argument(
        "--rank-actions",
        type=int,
        default=0,
        metavar="K",
        help="instead: does the critic rank actions as their returns do? At --rank-steps of "
        "--episodes episodes, the policy's action and K-1 random ones, each followed by the "
        "policy to the end (exact returns); writes ranking.csv",
    )
    p.add_argument(
        "--rank-steps",
        default="0,25,50,100",
        help="steps of each episode where --rank-actions branches (comma-separated)",
    )
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser(
        "sweep", help="train configs x seeds as Ray tasks (local by default, or a cluster)"
    )
    p.add_argument(
        "--config", action="append", required=True, help="preset TOML (repeat for several)"
    )
    p.add_argument("--seeds", default="0", help="e.g. 0-2 or 0,3,5")
    p.add_argument("--epochs", type=int, default=None, help="override loop.epochs")
    p.add_argument("--out", required=True, help="sweep folder; one run folder per trial")
    p.add_argument("--datasets", default="datasets", help="expert dataset root")
    p.add_argument("--max-concurrent", type=int, default=None, help="trials running at once")
    p.add_argument(
        "--num-cpus", type=int, default=None, help="CPUs of the local Ray (default: all cores)"
    )
    p.add_argument(
        "--address", default=None, help="an existing Ray cluster (default: start a local one)"
    )
    p.add_argument(
        "--niceness", type=int, default=0,
        help="each trial this much nicer than the sweep (0-19; Ray's own default is 15)",
    )  # fmt: skip
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("deploy", help="run a shipped/exported policy in simulation")
    p.add_argument("--task", choices=["push", "pick_and_place"], default="push")
    p.add_argument(
        "--target",
        choices=["pybullet", "can-mock"],
        default="pybullet",
        help="can-mock: over python-can's virtual bus to mock motors (real time)",
    )
    p.add_argument(
        "--policy",
        default=None,
        help="policy folder (default: policies/<task>_realistic) or 'expert'",
    )
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=2_000_000, help="first reset seed")
    p.add_argument("--gif", default=None, metavar="FILE.gif", help="GIF of episode 0")
    p.add_argument("--randomize", default=None, metavar="PROFILE", help=RANDOMIZE_HELP)
    p.add_argument(
        "--plot",
        default=None,
        metavar="FILE.png",
        help="joint position/velocity/acceleration/jerk of episode 0 with limits",
    )
    add_robot_option(p, None)
    add_view_options(p)
    p.set_defaults(func=cmd_deploy)

    p = sub.add_parser("eval", help="success rate of a policy over N episodes (seeds listed)")
    p.add_argument("--task", choices=["push", "pick_and_place"], default="push")
    p.add_argument("--policy", default=None, help="policy folder or 'expert'")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=3_000_000, help="first reset seed")
    p.add_argument("--randomize", default=None, metavar="PROFILE", help=RANDOMIZE_HELP)
    p.add_argument(
        "--write-card",
        action="store_true",
        help="write MODEL_CARD.md into the policy folder with this evaluation",
    )
    add_robot_option(p, None)
    add_view_options(p)
    p.set_defaults(func=cmd_eval)

    p = sub.add_parser("view", help="replay a recording (deploy/eval --record) in the 3D view")
    p.add_argument("file", help="a recording, FILE.npz")
    p.add_argument("--port", type=int, default=8080, help="the view's port (0: any free one)")
    p.set_defaults(func=cmd_view)

    p = sub.add_parser(
        "robustness", help="success under each perturbation factor alone and whole profiles"
    )
    p.add_argument("--task", choices=["push", "pick_and_place"], default="push")
    p.add_argument(
        "--policy",
        action="append",
        default=None,
        help="policy folder or 'expert'; repeat to compare policies side by side",
    )
    p.add_argument("--episodes", type=int, default=20, help="episodes per condition")
    p.add_argument("--seed", type=int, default=6_000_000, help="first reset seed")
    p.add_argument(
        "--factors", default=None, help="comma-separated factors (default: all), e.g. object.delay"
    )
    p.add_argument("--profiles", default="realistic,harsh", help="whole profiles to run too")
    p.add_argument("--out", default=None, help="report folder (default: the policy folder)")
    add_robot_option(p, None)
    p.set_defaults(func=cmd_robustness)

    p = sub.add_parser("package", help="turn a training run's checkpoint into a policy folder")
    p.add_argument("--run", required=True, help="run folder with checkpoint.pt")
    p.add_argument("--out", required=True, help="policy folder, e.g. policies/push")
    p.add_argument(
        "--command",
        dest="training_command",
        default="",
        help="the training command (for the model card)",
    )
    p.add_argument("--commit", default="", help="the commit that trained it")
    p.add_argument("--wall-clock", default="", help="training wall clock, e.g. '62 min'")
    p.add_argument(
        "--note", action="append", default=[], help="a limitation for the model card (repeatable)"
    )
    p.set_defaults(func=cmd_package)

    p = sub.add_parser("export", help="export a policy folder to ONNX/TorchScript (parity-checked)")
    p.add_argument("--policy", required=True, help="policy folder")
    p.add_argument("--format", default="onnx,torchscript")
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("plot", help="plots from runs (curves: the paper's Fig. 3)")
    p.add_argument("kind", choices=["curves"])
    p.add_argument("runs", nargs="+", help="run folders; *_s<seed> are grouped")
    p.add_argument("--out", default="docs/results/fig3_success.png")
    p.add_argument("--title", default=None, help="figure title (default: what is drawn)")
    p.add_argument(
        "--metric",
        default="success_rate",
        help="the progress CSV's column to draw (success_rate, critic_loss, q_mean, q_bias, "
        "wall_s, ...)",
    )
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser(
        "claims", help="the paper's Fig. 3 claims measured on runs (a markdown table)"
    )
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument(
        "runs", nargs="*", default=[], help="run or sweep folders; *_s<seed> are grouped"
    )
    p.add_argument("--per-seed", action="store_true", help="one row per run, not per config")
    p.add_argument("--figure", help="with --causes: also draw the shares into this PNG")
    what.add_argument(
        "--causes",
        help="a causes file (docs/results/causes.toml): each cause's share of the gap to the "
        "paper's figures, instead of the runs' table",
    )
    p.add_argument("--out", help="also write the table to this markdown file")
    p.set_defaults(func=cmd_claims)

    p = sub.add_parser("info", help="model, limits, configs and shipped policies")
    add_robot_option(p, DEFAULT_ROBOT)
    p.set_defaults(func=cmd_info)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except (FileNotFoundError, ValueError, RuntimeError) as exc:
        print(f"anthro-stack {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
