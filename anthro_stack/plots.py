"""Learning curves (the paper's Fig. 3) from training runs' ``progress.csv`` files."""

from __future__ import annotations

import csv
import json
import re
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from anthro_stack.fileio import atomic_path


def pyplot() -> Any:
    """matplotlib's pyplot on the Agg backend (figures for files, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: Path, dpi: int = 110) -> None:
    """``fig`` laid out, written atomically as a PNG at ``path``, and closed."""
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    pyplot().close(fig)


def progress_file(run: Path) -> Path:
    """A run folder's ``progress.csv``, or the run itself when it is a copy of one (the
    ``docs/results/*.csv`` files, named ``<config>_s<seed>.csv``)."""
    run = Path(run)
    return run if run.suffix == ".csv" else run / "progress.csv"


def pretrain_file(run: Path) -> Path:
    """A run's ``pretrain.json``; beside a copied ``X.csv``: ``X_pretrain.json``."""
    run = Path(run)
    return (
        run.with_name(f"{run.stem}_pretrain.json")
        if run.suffix == ".csv"
        else run / "pretrain.json"
    )


def find_runs(paths: Sequence[Path | str]) -> list[Path]:
    """Runs among ``paths``: a folder with a ``progress.csv``, a copy of one (``*.csv``), or a
    sweep folder (all its trials). Raises ``FileNotFoundError`` naming a path that is none."""
    runs: list[Path] = []
    for r in map(Path, paths):
        if progress_file(r).is_file():
            runs.append(r)
        elif r.is_dir() and any(r.glob("*/progress.csv")):
            runs.extend(sorted(p.parent for p in r.glob("*/progress.csv")))
        else:
            raise FileNotFoundError(f"{r} has no progress.csv (nor trial folders holding one)")
    return runs


def run_name(run: Path) -> str:
    """``<config>_s<seed>`` of a run folder or of a copied ``progress.csv``."""
    run = Path(run)
    return run.stem if run.suffix == ".csv" else run.name


def read_progress(run: Path) -> dict[str, np.ndarray]:
    with open(progress_file(run)) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{progress_file(run)} has no epochs yet")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def read_curve(run: Path, metric: str = "success_rate") -> dict[str, np.ndarray]:
    """Epoch and ``metric`` (a column of the run's progress CSV; default the eval success) of a
    run. For the success rate, with a ``pretrain.json`` (pre-training on the demonstrations;
    beside a copied ``X.csv``: ``X_pretrain.json``), its evaluation comes first as epoch -1."""
    c = read_progress(run)
    if metric not in c:
        raise ValueError(
            f"{progress_file(run)} has no column {metric!r}; valid: {', '.join(sorted(c))}"
        )
    pre = pretrain_file(run)
    if metric == "success_rate" and pre.is_file():
        rate = float(json.loads(pre.read_text()).get("success_rate", float("nan")))
        if np.isfinite(rate):
            return {
                "epoch": np.r_[-1.0, c["epoch"]],
                "success_rate": np.r_[rate, c["success_rate"]],
            }
    return {"epoch": c["epoch"], metric: c[metric]}


def group_runs(runs: list[Path]) -> dict[str, list[Path]]:
    """Group run folders by name without the trailing ``_s<seed>``."""
    groups: dict[str, list[Path]] = defaultdict(list)
    for r in runs:
        groups[re.sub(r"_s\d+$", "", run_name(r))].append(Path(r))
    return dict(groups)


def plot_curves(
    runs: list[Path], out: Path, title: str | None = None, metric: str = "success_rate"
) -> None:
    """Per configuration: each seed as a thin dashed line, the median over the epochs that all
    its seeds reached as a thick line with the min-max band (one legend entry per
    configuration). ``metric``: the progress CSV's column to draw (default the eval success);
    ``title`` defaults to what is drawn."""
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(10, 4.5))
    for i, (name, members) in enumerate(sorted(group_runs(runs).items())):
        curves = [read_curve(m, metric) for m in members]
        if len(members) > 1:
            for c in curves:
                ax.plot(
                    c["epoch"],
                    c[metric],
                    color=f"C{i}",
                    lw=0.8,
                    alpha=0.7,
                    ls="--",
                )
        # the epochs every seed reached (by value: a seed may lack the pre-training point)
        ep = np.array(sorted(set.intersection(*(set(c["epoch"].tolist()) for c in curves))))
        S = np.array(
            [[dict(zip(c["epoch"], c[metric], strict=True))[e] for e in ep] for c in curves]
        )
        ax.plot(
            ep,
            np.median(S, axis=0),
            color=f"C{i}",
            lw=2,
            label=f"{name} ({len(members)} seed{'s' if len(members) > 1 else ''})",
        )
        if len(members) > 1:
            ax.fill_between(ep, S.min(axis=0), S.max(axis=0), color=f"C{i}", alpha=0.2)
    if metric == "success_rate":
        ax.axhline(0.9, color="0.4", lw=0.8, ls=":")
        ax.set_xlabel("epoch (100 episodes; -1: after pre-training on the demonstrations)")
        ax.set_ylabel("success rate (50 eval episodes)")
        ax.set_ylim(-0.02, 1.02)
    else:
        ax.set_xlabel("epoch (100 episodes)")
        ax.set_ylabel(metric)
    ax.grid(alpha=0.3)
    # outside the axes: the curves run to the right edge; thin dashed lines are single seeds
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="median, range")
    if title is None:
        title = "eval success rate" if metric == "success_rate" else f"{metric} per epoch"
    ax.set_title(title)
    save_figure(fig, out)
