"""The ``anthro-stack`` subcommands (:mod:`anthro_stack.cli` parses the arguments): one
function per subcommand, ``cmd_<name>(args) -> exit status``, and the helpers they share.

Imports of heavy modules (pybullet, torch, can) happen inside the subcommand that needs them, so
``anthro-stack --help`` is instant. Nothing but :mod:`anthro_stack.cli` imports this module.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any


def cmd_model(args: argparse.Namespace) -> int:
    """A robot file checked whole: its description against the URDF, its command-layer tables
    and its CAN motor map (each with its one-line error)."""
    from anthro_stack.config import load_controller_config
    from anthro_stack.control.clearance_points import ClearancePoints
    from anthro_stack.robot import format_joint_table, load_robot, parse_urdf
    from anthro_stack.targets.can.config import load_can_config

    spec = load_robot(args.robot)  # checked against its URDF
    cfg = load_controller_config(robot=args.robot)
    can = load_can_config(robot=args.robot)
    c = cfg.clearance  # its links have collision shapes and are carried by the arm
    ClearancePoints.from_urdf(spec, c.links, c.object_links, c.margins(hand_free=True))
    print(f"robot {spec.name}: {spec.description}")
    print(f"arm joints (chain order): {', '.join(spec.arm_joints)}; ee frame: {spec.ee_frame}")
    grip = f"gripper: {spec.gripper.kind} {', '.join(spec.gripper.joints)}".rstrip()
    print(f"{grip} ({spec.gripper.drive} drive)")
    print(f"workspace: {cfg.workspace.lower} .. {cfg.workspace.upper} m; task region "
          f"{cfg.task_region.object_low} .. {cfg.task_region.object_high} m")  # fmt: skip
    print(f"max velocity (commanded joints): {cfg.max_velocity}")
    print(f"clearance links: {', '.join(cfg.clearance.links)}")
    ids = ", ".join(f"{n}={m.can_id}" for n, m in can.motors.items())
    print(f"CAN motors: {ids}")
    print(format_joint_table(parse_urdf(spec.urdf_path)))
    return 0


def cmd_compile(args: argparse.Namespace) -> int:
    """Compile (or load from numba's cache) every kernel the envs and the command layer run:
    one short episode per task, nominal and under the ``realistic`` profile."""
    import time

    import gymnasium as gym
    import numpy as np

    from anthro_stack.envs import ENV_IDS

    t0 = time.perf_counter()
    print("compiling the control kernels with numba (cached in the checkout's __pycache__)")
    for env_id in ENV_IDS.values():
        for profile in (None, "realistic"):
            env = gym.make(env_id, randomization=profile)
            env.reset(seed=0)
            for _ in range(3):
                env.step(np.zeros(4, dtype=np.float32))
            env.close()
    print(f"kernels ready in {time.perf_counter() - t0:.0f} s")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    import importlib

    module = importlib.import_module(f"anthro_stack.bench.{BENCHES[args.name]}")
    return int(module.main(args.rest))


@contextlib.contextmanager
def _view_sinks(
    args: argparse.Namespace, policy: str, target: str, robot: str
) -> Iterator[tuple[Any, ...]]:
    """The run's view sinks from ``--view`` (a live view of ``robot``, closed after the run;
    with a terminal, once Enter is pressed) and ``--record FILE`` (written after the run, also
    when it fails or is interrupted)."""
    sinks: list[Any] = []
    title = f"{args.task} · {policy} · {target} · {args.randomize or 'nominal'}"
    live = recorder = None
    if args.record and not str(args.record).endswith(".npz"):
        raise ValueError(f"--record {args.record}: a recording is a .npz file (a GIF: --gif)")
    if args.record:
        from anthro_stack.config import load_controller_config
        from anthro_stack.view.recording import Recorder

        rates = load_controller_config(robot=robot).rates
        meta = {
            "title": title, "task": args.task, "robot": robot, "policy": policy, "target": target,
            "profile": args.randomize or "nominal", "first_seed": args.seed,
            "control_hz": rates.control, "ticks_per_action": rates.ticks_per_action,
        }  # fmt: skip
        recorder = Recorder(args.record, meta)
        sinks.append(recorder)
    if args.view:
        from anthro_stack.view.live import LiveView
        from anthro_stack.view.server import scene_spec

        live = LiveView(scene_spec(args.task, title, robot), args.view_port)
        print(f"3D view: {live.url}", flush=True)
        sinks.append(live)
    try:
        yield tuple(sinks)
    finally:
        try:
            if recorder is not None:
                recorder.close()
                size = recorder.path.stat().st_size / 1024
                print(f"recording: {recorder.path} ({len(recorder.steps)} steps, {size:.0f} KiB)")
        finally:
            if live is not None:
                if sys.stdin.isatty():
                    input(f"the 3D view stays at {live.url}; press Enter to close it ")
                live.close()
                if live.dropped:
                    print(f"3D view: {live.dropped} of {live.sent + live.dropped} steps dropped")


def _plot_worst(worst: Any, path: Path, robot: str) -> None:
    """The worst episode's plot (:mod:`anthro_stack.view.worst`) of a run of ``robot`` to
    ``path``, if there was one."""
    from anthro_stack.command import stream_limits
    from anthro_stack.config import load_controller_config
    from anthro_stack.view.worst import plot_episode

    ep = worst.worst()
    if ep is None:
        return
    cfg = load_controller_config(robot=robot)
    v_max = stream_limits(cfg).max_velocity
    plot_episode(ep, v_max, cfg.robot.arm_joints, 1.0 / cfg.rates.control, path)
    print(f"wrote {path}")


def cmd_view(args: argparse.Namespace) -> int:
    """Replay a recording in the 3D view until Ctrl-C."""
    import threading

    from anthro_stack.robot import DEFAULT_ROBOT
    from anthro_stack.view.recording import load_recording
    from anthro_stack.view.server import scene_spec, serve_recording

    rec = load_recording(Path(args.file))
    title = str(rec.meta.get("title", args.file))
    stop = threading.Event()
    try:
        task, robot = str(rec.meta.get("task", "push")), str(rec.meta.get("robot", DEFAULT_ROBOT))
        serve_recording(rec, scene_spec(task, title, robot), args.port, stop)
    except KeyboardInterrupt:
        stop.set()
    return 0


def _default_policy(task: str, robot: str | None = None) -> str:
    """The policy `deploy`, `eval` and `robustness` use without --policy: for the anthro_arm
    the task's policy trained under the `realistic` profile, which matches the nominally
    trained one on the nominal scene and beats it under every profile and over the CAN mock
    rig (docs/results/robustness.md); for another robot ``policies/<robot>/<task>``."""
    from anthro_stack.paths import data_dir
    from anthro_stack.robot import DEFAULT_ROBOT

    if robot is None or robot == DEFAULT_ROBOT:
        return str(data_dir("policies") / f"{task}_realistic")
    folder = data_dir("policies") / robot / task
    if not folder.is_dir():
        raise ValueError(
            f"no shipped {task} policy for robot {robot!r}; pass --policy expert or a folder"
        )
    return str(folder)


def cmd_deploy(args: argparse.Namespace) -> int:
    from anthro_stack import deploy

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    policy = args.policy or _default_policy(args.task, args.robot)
    if args.target == "can-mock" and (args.gif or args.plot):
        raise ValueError("--gif and --plot are available with --target pybullet")
    agent = deploy.make_policy(args.task, policy, args.robot)
    with _view_sinks(args, policy, args.target, agent.robot.name) as sinks:
        if args.target == "can-mock":
            result = deploy.run_can(
                args.task, agent, args.episodes, args.seed,
                capture=deploy.Capture(sinks=sinks), randomization=args.randomize,
            )  # fmt: skip
        else:
            capture = deploy.Capture(
                frames=args.gif is not None, commands=args.plot is not None, sinks=sinks
            )
            result = deploy.run(args.task, agent, args.episodes, args.seed, capture, args.randomize)
    n = len(result.successes)
    print(
        f"{args.task} on {args.target}, policy {policy}, profile {args.randomize or 'nominal'}: "
        f"success {sum(result.successes)}/{n} "
        f"= {100 * result.success_rate:.1f} % (seeds {result.seeds[0]}..{result.seeds[-1]})"
    )
    if result.statuses:  # (the CAN path counts the guard's status per tick)
        total = sum(result.statuses.values())
        share = ", ".join(
            f"{k} {100 * v / total:.2f} %" for k, v in sorted(result.statuses.items())
        )
        print(f"  ticks by status: {share}")
    if result.overruns:
        worst = max(late for _, _, late in result.overruns)
        print(
            f"  host loop overran (a tick more than one period late) in {len(result.overruns)} "
            f"episodes, worst {worst * 1e3:.0f} ms: seeds "
            + ", ".join(f"{seed} ({n}x, {late * 1e3:.0f} ms)" for seed, n, late in result.overruns)
        )
    for seed, fault in result.faults:
        print(f"  fault in episode of seed {seed}: {fault}")
    if args.gif is not None:
        deploy.write_gif(result.frames, Path(args.gif))
        print(f"GIF of episode 0: {args.gif}")
    if args.plot is not None:
        from anthro_stack.command import stream_limits
        from anthro_stack.config import load_controller_config

        cfg = load_controller_config(robot=agent.robot.name)
        deploy.plot_commands(
            result.commands, stream_limits(cfg), cfg.robot.arm_joints, 1.0 / cfg.rates.control,
            Path(args.plot),
        )  # fmt: skip
        print(f"trajectory plot of episode 0: {args.plot}")
    return 0


def _git_commit() -> str | None:
    """The checkout's commit (short hash, ``+changes`` if the code, models or controller
    configs differ from it; docs do not count), or None outside a git checkout."""
    import subprocess

    root = Path(__file__).resolve().parent.parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=root,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        diff = subprocess.run(
            ["git", "diff", "--quiet", "HEAD", "--", "anthro_stack", "models", "controllers"],
            cwd=root,
        ).returncode
    except (OSError, subprocess.CalledProcessError):
        return None
    # git diff --quiet: 0 same, 1 different, anything else an error (e.g. a commit running)
    return head + {0: "", 1: "+changes"}.get(diff, "+unknown")


def cmd_eval(args: argparse.Namespace) -> int:
    from anthro_stack import deploy

    policy = args.policy or _default_policy(args.task, args.robot)
    commit = _git_commit() if args.write_card else None  # the code this evaluation runs
    if args.randomize is not None and args.write_card:
        raise ValueError("--write-card records the nominal evaluation; drop --randomize")
    from anthro_stack.view.worst import WorstEpisode

    agent = deploy.make_policy(args.task, policy, args.robot)
    robot = agent.robot.name
    worst = WorstEpisode()
    with _view_sinks(args, policy, "pybullet", robot) as sinks:
        capture = deploy.Capture(sinks=(*sinks, worst))
        result = deploy.run(args.task, agent, args.episodes, args.seed, capture, args.randomize)
    if args.write_card:
        _plot_worst(worst, Path(policy) / "worst_episode.png", robot)
        from anthro_stack.export.card import write_model_card
        from anthro_stack.export.policy import read_metadata

        command = (
            f"anthro-stack eval --task {args.task} --policy {policy} "
            f"--episodes {args.episodes} --seed {args.seed} --write-card"
        )
        if args.robot is not None:
            command += f" --robot {args.robot}"
        # the scripted expert on the same seeds, for the card's comparison
        expert = deploy.run(
            args.task, deploy.make_policy(args.task, "expert", robot), args.episodes, args.seed
        )
        card = write_model_card(
            Path(policy),
            read_metadata(Path(policy)),
            result.seeds,
            result.successes,
            command,
            commit,
            summary=result.summary(),
            expert_summary=expert.summary(),
        )
        print(f"model card: {card}")
    m = result.summary()
    profile = args.randomize or "nominal"
    ep = worst.worst()
    if ep is not None:
        verdict = "success" if ep.success else "failure"
        print(f"worst episode: seed {ep.seed}, {verdict}, return {ep.episode_return:.0f}")
    print(
        f"eval {args.task}, policy {policy}, profile {profile}: "
        f"{sum(result.successes)}/{len(result.successes)} "
        f"= {100 * result.success_rate:.1f} %, seeds {result.seeds[0]}..{result.seeds[-1]}\n"
        f"  mean return {m['mean_return']:.2f}, mean steps to success "
        f"{m['mean_steps_to_success']:.1f}, RMS commanded acceleration "
        f"{m['rms_acceleration']:.3f} rad/s^2, RMS jerk {m['rms_jerk']:.2f} rad/s^3, "
        f"ticks at a limit {100 * m['at_limit_fraction']:.2f} %"
    )
    return 0


def cmd_package(args: argparse.Namespace) -> int:
    from anthro_stack.export.package import package_run

    extra = {
        k: v
        for k, v in (
            ("command", args.training_command),
            ("commit", args.commit),
            ("wall_clock", args.wall_clock),
        )
        if v
    }
    if args.note:
        extra["notes"] = list(args.note)
    meta = package_run(Path(args.run), Path(args.out), training_extra=extra)
    print(f"packaged {args.run} (epoch {meta['training']['epochs']}) into {args.out}")
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    from anthro_stack.export.policy import export_policy

    formats = tuple(f.strip() for f in args.format.split(",") if f.strip())
    diffs = export_policy(Path(args.policy), formats)
    for fmt, d in diffs.items():
        print(f"{fmt}: written, max |diff| vs eager on 10000 inputs = {d:.2e} (limit 1e-5)")
    return 0


def cmd_info(args: argparse.Namespace) -> int:
    from anthro_stack.config import load_controller_config
    from anthro_stack.paths import controller_config_path, data_dir
    from anthro_stack.robot import DEFAULT_ROBOT, format_joint_table, joint_table, robot_names

    cfg = load_controller_config(robot=args.robot)
    print(format_joint_table(joint_table(cfg.robot)))
    print(f"\ncontroller config: {controller_config_path()} + controllers/robots/{args.robot}.toml")
    print(
        f"  rates: physics {cfg.rates.physics} Hz, control {cfg.rates.control} Hz, "
        f"policy {cfg.rates.policy} Hz"
    )
    print(f"  workspace: {cfg.workspace.lower} .. {cfg.workspace.upper} m")
    print(
        f"  max velocity {cfg.max_velocity}, acceleration {cfg.max_acceleration}, "
        f"jerk {cfg.max_jerk}"
    )
    training = data_dir("controllers") / "training"
    # the paper's and the shipped policies' at the top, then experiments/NAME
    names = [p.relative_to(training).with_suffix("").as_posix() for p in training.rglob("*.toml")]
    print(f"training presets: {', '.join(sorted(names, key=lambda n: (n.count('/'), n)))}")
    try:
        root = data_dir("policies")
        policies = sorted(p.parent.relative_to(root).as_posix() for p in root.rglob("policy.json"))
    except FileNotFoundError:
        policies = []
    print(f"shipped policies: {', '.join(policies) if policies else 'none'}")
    print(f"robots (controllers/robots): {', '.join(robot_names())}; default {DEFAULT_ROBOT}")
    if args.robot == DEFAULT_ROBOT:
        for task in ("push", "pick_and_place"):
            print(f"  default for --task {task}: {_default_policy(task)}")
    return 0


def cmd_collect_expert(args: argparse.Namespace) -> int:
    from anthro_stack.envs.dataset import DatasetKey, collect_expert

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    key = DatasetKey(args.task, args.command_state, args.randomize, args.robot)
    kept, attempted = collect_expert(
        key, args.episodes, Path(args.out), seed=args.seed, workers=args.workers
    )
    print(
        f"{args.task} ({args.robot}): kept {kept} successful episodes of {attempted} "
        f"({100 * kept / attempted:.1f} % expert success), seeds {args.seed}..."
        f"{args.seed + attempted - 1}, profile {args.randomize}, dataset under {args.out}"
    )
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    from anthro_stack.rl.config import load_train_config
    from anthro_stack.runs import train_run, with_overrides

    cfg = with_overrides(
        load_train_config(Path(args.config)), args.epochs, args.collector, args.precision,
        args.workers, args.rollout_workers, args.address, args.robot,
    )  # fmt: skip
    rows = train_run(cfg, args.seed, Path(args.out), Path(args.datasets), resume=args.resume)
    if rows:
        print(f"last epoch {int(rows[-1]['epoch'])}: eval success {rows[-1]['success_rate']:.2f}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from anthro_stack.runs import SweepCluster, parse_seeds, sweep

    if args.max_concurrent is not None and args.max_concurrent < 1:
        raise ValueError(f"--max-concurrent must be >= 1, got {args.max_concurrent}")
    results = sweep(
        [Path(c) for c in args.config],
        parse_seeds(args.seeds),
        Path(args.out),
        epochs=args.epochs,
        datasets=Path(args.datasets),
        cluster=SweepCluster(
            address=args.address,
            num_cpus=args.num_cpus,
            max_concurrent=args.max_concurrent,
            niceness=args.niceness,
        ),
    )
    print(f"sweep done: {len(results)} trials under {args.out}; plot them with")
    print(f"  anthro-stack plot curves {args.out} --out {Path(args.out) / 'curves.png'}")
    return 0


def cmd_analyze(args: argparse.Namespace) -> int:
    from anthro_stack.analysis import (
        analysis_file,
        analyze_run,
        rank_actions,
        summarize,
        summarize_ranking,
    )

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    if args.rank_actions:
        steps = tuple(int(x) for x in args.rank_steps.split(","))
        rows = rank_actions(
            Path(args.run), args.rank_actions, args.episodes, steps, args.seed, args.clip_limit
        )
        print(summarize_ranking(rows))
        return 0
    results = analyze_run(Path(args.run), args.episodes, args.seed, args.clip_limit)
    print(summarize(results))
    print(f"per episode: {analysis_file(Path(args.run), args.clip_limit)}")
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from anthro_stack.plots import find_runs, plot_curves

    plot_curves(find_runs(args.runs), Path(args.out), title=args.title, metric=args.metric)
    print(f"wrote {args.out}")
    return 0


def cmd_claims(args: argparse.Namespace) -> int:
    from anthro_stack.claims import measure, table
    from anthro_stack.fileio import write_bytes_atomic
    from anthro_stack.plots import find_runs

    if args.causes and args.per_seed:
        raise SystemExit("claims: --per-seed is for run folders; a causes file pairs runs")
    if args.figure and not args.causes:
        raise SystemExit("claims: --figure draws a causes file's shares; give --causes")
    if args.causes:
        from anthro_stack import gap

        shares = gap.apportion(gap.load_causes(Path(args.causes)))
        text = gap.table(shares)
        if args.figure:
            gap.plot(shares, Path(args.figure))
            print(f"wrote {args.figure}")
    else:
        text = table(measure(find_runs(args.runs), per_seed=args.per_seed))
    print(text, end="")
    if args.out:
        write_bytes_atomic(Path(args.out), text.encode())
        print(f"wrote {args.out}")
    return 0


BENCHES = {
    "epoch": "epoch",
    "markov-gap": "markov_gap",
    "contact-audit": "contact_audit",
    "ik": "ik",
    "command-layer": "command_layer",
    "env-throughput": "env_throughput",
    "hil-loop": "hil_loop",
    "train-throughput": "train_throughput",
    "runtime-latency": "runtime_latency",
    "sweep": "sweep_overhead",
}


def cmd_robustness(args: argparse.Namespace) -> int:
    from anthro_stack import deploy, robustness
    from anthro_stack.fileio import write_bytes_atomic

    policies = args.policy or [_default_policy(args.task, args.robot)]
    if len(policies) > 1 and args.out is None:
        raise ValueError("--out is needed with several --policy (one report folder each)")
    factors = None if args.factors is None else [f for f in args.factors.split(",") if f]
    profiles = tuple(p for p in args.profiles.split(",") if p)
    from anthro_stack.view.worst import WorstEpisode

    results: dict[str, list[robustness.Row]] = {}
    for i, policy in enumerate(policies):
        worst = WorstEpisode()
        agent = deploy.make_policy(args.task, policy, args.robot)
        rows = robustness.sweep(
            args.task, agent, args.episodes, args.seed, factors, profiles, worst=worst
        )
        results[policy] = rows
        out = Path(policy) / "robustness" if args.out is None else Path(args.out)
        if len(policies) > 1:
            out = out / f"{i}_{Path(policy).name}"
        _plot_worst(worst, out / "worst_episode.png", agent.robot.name)
        for path in robustness.write_report(rows, out, f"{args.task}, policy {policy}"):
            print(f"wrote {path}")
        for r in rows:
            if not r.condition.factor:
                print(f"  {policy}, {r.condition.name}: success {100 * r.success_rate:.1f} %")
    if len(policies) > 1:
        path = Path(args.out) / "comparison.md"
        write_bytes_atomic(path, robustness.comparison(results).encode())
        print(f"wrote {path}")
    return 0
