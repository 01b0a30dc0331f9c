"""How much of the gap to the paper each cause accounts for, measured on pairs of runs.

A cause is one change between two training runs of the same task and seed (``base`` and
``changed``, their ``progress.csv`` files or run folders). A causes file lists them
(``docs/results/causes.toml``), read with the one TOML loader. For each paper claim with a
figure (:data:`PAPER`) and each cause of its task, :func:`apportion` measures the claim's window
mean on both runs and reports the change, its standard error and its share of the gap between
the base run and the paper's figure: ``(changed - base) / (paper - base)``. A share of 1 closes
the gap; a change within two standard errors is not told apart from the evaluation's noise.

The standard error of a window's mean is the larger of the binomial one (``EVAL_EPISODES``
episodes per evaluation, its variance at least that of one success or failure in them) and
the window's own epoch-to-epoch spread over the root of its length, so a policy that swings
between epochs counts as noisy as it is. It is the evaluation's noise only: with one seed per
run, how much another seed would change a run is not in it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from anthro_stack.claims import EVAL_EPISODES, evaluations, fmt
from anthro_stack.plots import pyplot, read_progress, save_figure
from anthro_stack.tomlio import ConfigError, load_dataclass

__all__ = [
    "PAPER", "Cause", "CausesFile", "Claim", "Share", "apportion", "load_causes", "plot", "table",
]  # fmt: skip


@dataclass(frozen=True)
class Claim:
    """A claim of the paper with a figure: its success over evaluations ``lo``..``hi``."""

    name: str
    task: str
    lo: int
    hi: int
    paper: float


#: the paper's Fig. 3 claims that carry a figure (read from its curves and text: Push about 0.9
#: by epoch 75 and after the clip change at epoch 100; Pick-and-Place near 0.9 at the end)
PAPER = (
    Claim("Push ≈ 0.9 by epoch 75", "push", 66, 75, 0.9),
    Claim("Push ≈ 0.9 after the clip change", "push", 100, 119, 0.9),
    Claim("Pick-and-Place ≈ 0.9 at the end", "pick_and_place", 100, 119, 0.9),
)


@dataclass(frozen=True)
class Cause:
    """One change between two runs of the same task and seed; paths relative to the file."""

    name: str
    task: str
    base: str
    changed: str
    change: str = ""

    def __post_init__(self) -> None:
        tasks = sorted({c.task for c in PAPER})
        if self.task not in tasks:
            raise ConfigError(f"task={self.task!r}; valid: {', '.join(tasks)}")


@dataclass(frozen=True)
class CausesFile:
    """A causes file: its ``[[cause]]`` tables."""

    cause: tuple[Cause, ...]

    def __post_init__(self) -> None:
        if not self.cause:
            raise ConfigError("cause: no [[cause]] table; a causes file lists at least one")


@dataclass(frozen=True)
class Share:
    """One cause measured on one claim (``nan`` where a run lacks the claim's epochs)."""

    claim: Claim
    cause: Cause
    base: float
    changed: float
    se: float  # standard error of changed - base

    @property
    def delta(self) -> float:
        return self.changed - self.base

    @property
    def share(self) -> float:
        gap = self.claim.paper - self.base
        return self.delta / gap if gap > 0 else float("nan")

    @property
    def resolved(self) -> bool:
        """The change is larger than two standard errors."""
        return bool(abs(self.delta) > 2 * self.se)


def load_causes(path: Path) -> tuple[Cause, ...]:
    """The causes of a causes file (the one TOML loader); run paths resolved against the
    file's folder and required to exist."""
    causes = load_dataclass(CausesFile, path).cause
    for i, c in enumerate(causes):
        for key in ("base", "changed"):
            run = path.parent / getattr(c, key)
            if not run.exists():
                raise ConfigError(f"{path}: cause[{i}].{key}: no such run {run}")
    return tuple(
        replace(c, base=str(path.parent / c.base), changed=str(path.parent / c.changed))
        for c in causes
    )


def window(run: Path, lo: int, hi: int) -> tuple[float, float]:
    """Mean eval success over epochs lo..hi of a run and its standard error; ``nan`` unless
    the run has every one of those epochs."""
    p = read_progress(run)
    w = evaluations(p["epoch"].astype(int), p["success_rate"], lo, hi)
    if not w.size:
        return float("nan"), float("nan")
    m = float(w.mean())
    binomial = np.sqrt(max(m * (1 - m), 1 / EVAL_EPISODES) / (EVAL_EPISODES * w.size))
    spread = float(w.std(ddof=1)) / np.sqrt(w.size) if w.size > 1 else 0.0
    return m, float(max(binomial, spread))


def apportion(causes: Sequence[Cause], claims: Sequence[Claim] = PAPER) -> list[Share]:
    """Each cause measured on each claim of its task, in the causes' order per claim."""
    out = []
    for claim in claims:
        for c in causes:
            if c.task != claim.task:
                continue
            b, sb = window(Path(c.base), claim.lo, claim.hi)
            x, sx = window(Path(c.changed), claim.lo, claim.hi)
            out.append(Share(claim, c, b, x, float(np.hypot(sb, sx))))
    return out


def table(shares: Sequence[Share]) -> str:
    """A markdown table per claim: each cause's base and changed success, the change with its
    standard error, and its share of the base run's gap to the paper."""
    lines: list[str] = []
    for claim in dict.fromkeys(s.claim for s in shares):
        lines += [
            f"**{claim.name}** (paper {claim.paper:.2f}; mean eval success over epochs "
            f"{claim.lo}-{claim.hi})",
            "",
            "| cause | change | base | changed | change ± se | share of the gap |",
            "|---|---|---|---|---|---|",
        ]
        for s in (s for s in shares if s.claim == claim):
            told = "" if not np.isfinite(s.delta) or s.resolved else " (within 2 se)"
            lines.append(
                f"| {s.cause.name} | {s.cause.change} | {fmt(s.base, '.3f')} | "
                f"{fmt(s.changed, '.3f')} | "
                f"{fmt(s.delta, '+.3f')} ± {fmt(s.se, '.3f')} | {fmt(s.share, '+.0%')}{told} |"
            )
        lines.append("")
    return "\n".join(lines)


def plot(shares: Sequence[Share], path: Path) -> None:
    """One panel per claim: each cause's change of the success (bars, ±2 standard errors);
    the title gives the gap between the causes' base runs and the paper, for scale."""
    plt = pyplot()
    claims = list(dict.fromkeys(s.claim for s in shares))
    rows = [[s for s in shares if s.claim == c] for c in claims]
    height = 1.0 + 0.38 * sum(len(r) + 2 for r in rows)
    fig, axes = plt.subplots(len(claims), 1, figsize=(8.5, height), squeeze=False)
    for ax, claim, row in zip(axes[:, 0], claims, rows, strict=True):
        y = np.arange(len(row))[::-1]
        delta = np.array([x.delta for x in row])
        err = 2 * np.array([x.se for x in row])
        shown = np.isfinite(delta)
        colour = ["tab:green" if d > 0 else "tab:red" for d in np.nan_to_num(delta)]
        ax.barh(y[shown], delta[shown], xerr=err[shown], color=np.array(colour)[shown],
                alpha=0.8, capsize=3)  # fmt: skip
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_yticks(y, [x.cause.name for x in row], fontsize=8)
        ax.set_xlabel("change of the mean eval success (bars: ±2 standard errors)", fontsize=8)
        gaps = [claim.paper - x.base for x in row if np.isfinite(x.base)]
        scale = (
            f"\nthe base runs' gap to the paper: {min(gaps):.2f}-{max(gaps):.2f}" if gaps else ""
        )
        ax.set_title(f"{claim.name} (epochs {claim.lo}-{claim.hi}; paper {claim.paper:.2f}"
                     f"{scale})", fontsize=9)  # fmt: skip
        reach = np.nan_to_num(np.abs(delta) + err)
        ax.set_xlim(-max(0.3, reach.max()), max(0.3, reach.max()))
    save_figure(fig, path)
