"""The paper's Fig. 3 claims beside ours, computed from training runs' ``progress.csv`` files.

The paper (DDPG + HER + expert data + action clip scaling, ``../shared/paper.md``) states in
words and one figure: Push reaches about 90 % success by epoch 75 with small fluctuation;
expert data makes the early stage faster; without it Push learns late and fluctuates across
its three seeds; Pick-and-Place learns more slowly, ends near 90 %, and does not learn at all
without expert data; after the clip change at epoch 100 the success fluctuates less. This
module measures the same quantities on our runs, per configuration (run folders named
``<config>_s<seed>`` are grouped, as ``plot curves`` does):

- the success at epochs 25, 50, 75 and 99 as the mean of the 5 evaluations ending there (one
  evaluation is 50 episodes, so a single epoch has a binomial standard error of up to 0.07),
  and the mean over epochs 100-119 (the narrower clip);
- the first epoch whose evaluation is above 0.2 and above 0.5;
- the fluctuation: the standard deviation of the success over epochs 90-99 (before the clip
  change) and 100-109 and 110-119 (after it), beside the standard deviation the evaluation's
  sampling alone gives at that mean, ``sqrt(p (1 - p) / 50)``;
- with several seeds, the median over seeds of each figure, and the first epochs of every
  seed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from anthro_stack.plots import find_runs, group_runs, read_progress, run_name

__all__ = ["ConfigClaims", "evaluations", "find_runs", "fmt", "measure", "table"]

#: epochs at which the success is compared (the paper reads its curve at 75)
CHECKPOINTS = (25, 50, 75, 99)
#: evaluations averaged up to a checkpoint
WINDOW = 5
#: windows of 10 epochs whose spread is compared: before and after the clip change at 100
SPREAD_WINDOWS = ((90, 99), (100, 109), (110, 119))
#: eval episodes per epoch (the paper's 50)
EVAL_EPISODES = 50


@dataclass(frozen=True)
class SeedClaims:
    """One run's figures (``nan`` where the run did not reach the epochs needed)."""

    epochs: int
    at: tuple[float, ...]  # mean success over the WINDOW evaluations ending at each CHECKPOINT
    after_change: float  # mean over epochs 100-119
    first_02: float  # first epoch with success > 0.2 (nan: never)
    first_05: float
    spread: tuple[float, ...]  # std over each SPREAD_WINDOW
    sampling: tuple[float, ...]  # binomial std at each window's mean


@dataclass(frozen=True)
class ConfigClaims:
    """A configuration's figures: the median over its seeds."""

    name: str
    seeds: int
    epochs: int  # the fewest epochs any of its seeds ran
    at: tuple[float, ...]
    after_change: float
    first_02: tuple[float, ...]  # per seed
    first_05: tuple[float, ...]
    spread: tuple[float, ...]
    sampling: tuple[float, ...]


def evaluations(epoch: np.ndarray, success: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """The evaluations of epochs lo..hi, or an empty array unless all of them exist."""
    sel = (epoch >= lo) & (epoch <= hi)
    return success[sel] if int(sel.sum()) == hi - lo + 1 else np.array([])


def _first(epoch: np.ndarray, success: np.ndarray, level: float) -> float:
    hit = np.flatnonzero(success > level + 1e-9)
    return float(epoch[hit[0]]) if hit.size else float("nan")


def seed_claims(run: Path) -> SeedClaims:
    p = read_progress(run)
    epoch, success = p["epoch"].astype(int), p["success_rate"]
    nan = float("nan")

    def mean(lo: int, hi: int) -> float:
        w = evaluations(epoch, success, lo, hi)
        return float(w.mean()) if w.size else nan

    spread, sampling = [], []
    for lo, hi in SPREAD_WINDOWS:
        w = evaluations(epoch, success, lo, hi)
        spread.append(float(w.std()) if w.size else nan)
        m = float(w.mean()) if w.size else nan
        sampling.append(float(np.sqrt(m * (1 - m) / EVAL_EPISODES)) if w.size else nan)
    return SeedClaims(
        epochs=int(epoch.max()) + 1,
        at=tuple(mean(c - WINDOW + 1, c) for c in CHECKPOINTS),
        after_change=mean(100, 119),
        first_02=_first(epoch, success, 0.2),
        first_05=_first(epoch, success, 0.5),
        spread=tuple(spread),
        sampling=tuple(sampling),
    )


def _median(values: Sequence[float]) -> float:
    """Median over seeds; ``nan`` if any seed lacks the figure (a figure of fewer seeds than the
    row names would mislead)."""
    a = np.asarray(values, dtype=float)
    return float(np.median(a)) if a.size and np.isfinite(a).all() else float("nan")


def measure(runs: Sequence[Path], per_seed: bool = False) -> list[ConfigClaims]:
    """Figures per configuration (sorted by name) of the given run folders; ``per_seed``: one
    row per run folder instead."""
    groups = {run_name(r): [Path(r)] for r in runs} if per_seed else group_runs(list(runs))
    out = []
    for name, members in sorted(groups.items()):
        s = [seed_claims(m) for m in members]
        out.append(
            ConfigClaims(
                name=name,
                seeds=len(s),
                epochs=min(x.epochs for x in s),
                at=tuple(_median([x.at[i] for x in s]) for i in range(len(CHECKPOINTS))),
                after_change=_median([x.after_change for x in s]),
                first_02=tuple(x.first_02 for x in s),
                first_05=tuple(x.first_05 for x in s),
                spread=tuple(_median([x.spread[i] for x in s]) for i in range(len(SPREAD_WINDOWS))),
                sampling=tuple(
                    _median([x.sampling[i] for x in s]) for i in range(len(SPREAD_WINDOWS))
                ),
            )
        )
    return out


def fmt(x: float, spec: str = ".2f") -> str:
    """``x`` formatted by ``spec``; "-" for a figure a run lacks (``nan``)."""
    return "-" if not np.isfinite(x) else format(x, spec)


def _e(xs: Sequence[float]) -> str:
    return " / ".join("never" if not np.isfinite(x) else f"{int(x)}" for x in xs)


def table(claims: Sequence[ConfigClaims]) -> str:
    """A markdown table, one row per configuration ("never": not within the run's epochs)."""
    at = " | ".join(f"ep. {c - WINDOW + 1}-{c}" for c in CHECKPOINTS)
    spread = " | ".join(f"std {lo}-{hi} (sampling)" for lo, hi in SPREAD_WINDOWS)
    head = (
        f"| config | seeds | epochs | {at} | mean 100-119 | first > 0.2 | first > 0.5 | {spread} |"
    )
    n = head.count("|") - 1
    lines = [head, "|" + "---|" * n]
    for c in claims:
        cells = [c.name, str(c.seeds), str(c.epochs)]
        cells += [fmt(x) for x in c.at] + [fmt(c.after_change)]
        cells += [_e(c.first_02), _e(c.first_05)]
        cells += [
            f"{fmt(s, '.3f')} ({fmt(b, '.3f')})" for s, b in zip(c.spread, c.sampling, strict=True)
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
