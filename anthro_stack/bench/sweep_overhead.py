"""Sweep overhead: the epoch wall clock of trials run through ``anthro-stack sweep``, one per
core, against the same preset trained alone on the otherwise idle machine, in one run.

First one ``train`` run of the preset alone (seed 0), then a sweep of the same preset over
seeds 0 .. trials-1 on a private local Ray instance (one CPU per trial, all at once, the
sweep's own priority), each for ``--epochs`` epochs into a temporary folder. A figure is the
median of the runs' per-epoch wall clock (``progress.csv``'s ``wall_s``: training episodes,
updates and evaluation) over every epoch but the first, which also pays for the process's
warm-up (imports, compiled kernels, the first env). Printed: seconds per epoch alone, per swept
trial, and their ratio (issue 15's target: within 1.2x). Nothing else should run meanwhile.

Run: ``anthro-stack bench sweep [--epochs 3] [--config PRESET] [--datasets DIR]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from anthro_stack.paths import data_dir

DEFAULT_PRESET = "push_paper_no_expert"  # the paper's setting with no dataset to collect first


def epoch_seconds(rows: Sequence[dict[str, float]]) -> float:
    """Median ``wall_s`` of a run's epochs after its first [s]."""
    if len(rows) < 2:
        raise ValueError(f"need at least 2 epochs to leave out the first, got {len(rows)}")
    return statistics.median(r["wall_s"] for r in rows[1:])


def measure(
    config: Path,
    epochs: int,
    trials: int,
    datasets: Path,
    report: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Seconds per epoch alone (``"alone"``) and per swept trial (``"swept"``: by trial name),
    as the module docstring describes."""
    from anthro_stack.rl.config import load_train_config
    from anthro_stack.runs import SweepCluster, read_rows, sweep, train_run, with_overrides

    cfg = with_overrides(load_train_config(config), epochs=epochs)
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        alone = Path(tmp) / "alone"
        report(f"alone: {config.stem}, seed 0, {epochs} epochs")
        train_run(cfg, 0, alone, datasets, progress=False)
        report(f"swept: {trials} trials of {config.stem} at once")
        swept = Path(tmp) / "sweep"
        done = sweep([config], list(range(trials)), swept, epochs=epochs, datasets=datasets,
                     cluster=SweepCluster(num_cpus=trials), report=report)  # fmt: skip
        return {
            "alone": epoch_seconds(read_rows(alone)),
            "swept": {n: epoch_seconds(read_rows(swept / n)) for n in sorted(done)},
        }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="anthro-stack bench sweep",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--epochs", type=int, default=3, help="epochs per run (>= 2)")
    parser.add_argument(
        "--config",
        default=str(data_dir("controllers") / "training" / f"{DEFAULT_PRESET}.toml"),
        help="training preset (default: push_paper_no_expert, which needs no dataset)",
    )
    parser.add_argument("--datasets", default="datasets", help="expert dataset root")
    parser.add_argument(
        "--trials", type=int, default=os.cpu_count() or 1, help="swept trials (default: cores)"
    )
    args = parser.parse_args(argv)
    if args.epochs < 2:
        parser.error(f"--epochs must be >= 2 (the first epoch is left out), got {args.epochs}")
    if args.trials < 1:
        parser.error(f"--trials must be >= 1, got {args.trials}")
    import anthro_stack  # noqa: F401  (registers the env ids)

    got = measure(Path(args.config), args.epochs, args.trials, Path(args.datasets))
    alone = got["alone"]
    print(f"seconds per epoch (median of epochs 1..{args.epochs - 1}, evaluation included):")
    print(f"  alone on the machine              {alone:6.1f} s")
    for name, s in got["swept"].items():
        print(f"  swept trial {name:20s}  {s:6.1f} s   {s / alone:.2f}x alone")
    worst = max(got["swept"].values()) / alone
    print(f"  slowest swept trial: {worst:.2f}x the run alone (target: <= 1.2x)")
    return 0
