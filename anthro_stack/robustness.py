"""How far a policy can be trusted off its training simulator: success under each perturbation
factor alone, over the magnitudes each factor declares, and under whole profiles.

Every condition runs the same episodes (reset seeds ``seed .. seed + N - 1``, so the cubes and
goals are the same and only the perturbation differs) through :func:`anthro_stack.deploy.run`,
the path ``anthro-stack eval`` takes. Writes ``robustness.csv``, ``robustness.md`` and
``robustness.png`` (success against magnitude, one panel per factor).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from anthro_stack import deploy
from anthro_stack.fileio import atomic_path
from anthro_stack.randomization import FACTORS, NOMINAL, Profile, factor_key, load_profile
from anthro_stack.view.worst import WorstEpisode


@dataclass(frozen=True)
class Condition:
    """One row of the sweep: ``factor`` at ``magnitude`` ("" for nominal and whole profiles)."""

    name: str
    profile: Profile
    factor: str = ""
    magnitude: object = ""


@dataclass(frozen=True)
class Row:
    condition: Condition
    episodes: int
    success_rate: float
    mean_return: float
    mean_steps_to_success: float


def conditions(factors: list[str] | None, profiles: list[str]) -> list[Condition]:
    """Nominal, each factor alone at each of its sweep magnitudes (with the MIT motor model for
    the factors that act only on it), then each whole profile."""
    keys = [factor_key(n) for n in FACTORS]
    chosen = keys if factors is None else factors
    unknown = sorted(set(chosen) - set(keys))
    if unknown:
        raise ValueError(f"unknown factor(s) {', '.join(unknown)}; valid: {', '.join(keys)}")
    out = [Condition("nominal", NOMINAL)]
    mit = NOMINAL.with_factor("motor.model", "mit_pd")
    for key in chosen:
        meta = FACTORS[key.replace(".", "_", 1)].metadata
        base = mit if meta["mit_only"] else NOMINAL  # (gains and friction act on MIT motors)
        for m in meta["sweep"]:
            out.append(Condition(f"{key}={m}", base.with_factor(key, m), key, m))
    out += [Condition(f"profile {p}", load_profile(p)) for p in profiles]
    return out


def sweep(
    task: str,
    policy: str | Path | deploy.Policy,
    episodes: int,
    seed: int,
    factors: list[str] | None = None,
    profiles: tuple[str, ...] = ("realistic", "harsh"),
    progress: bool = True,
    worst: WorstEpisode | None = None,
) -> list[Row]:
    """Every condition's success over the same ``episodes`` seeds from ``seed``; ``worst``
    keeps the worst episode of them all, labelled with its condition."""
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    agent = deploy.make_policy(task, policy)
    rows: list[Row] = []
    todo = conditions(factors, list(profiles))
    bar = tqdm(todo, desc=f"robustness {task}", unit="condition", disable=not progress)
    for c in bar:
        bar.set_postfix_str(c.name)
        sinks: tuple[WorstEpisode, ...] = ()
        if worst is not None:
            worst.label, sinks = c.name, (worst,)
        capture = deploy.Capture(progress=False, sinks=sinks)
        r = deploy.run(task, agent, episodes, seed, capture, c.profile)
        m = r.summary()
        rows.append(
            Row(c, episodes, m["success_rate"], m["mean_return"], m["mean_steps_to_success"])
        )
    return rows


COLUMNS = ("condition", "factor", "magnitude", "unit", "episodes", "success_rate",
           "mean_return", "mean_steps_to_success")  # fmt: skip


def _unit(factor: str) -> str:
    return str(FACTORS[factor.replace(".", "_", 1)].metadata["unit"]) if factor else ""


def write_csv(rows: list[Row], path: Path) -> None:
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            c = r.condition
            w.writerow([c.name, c.factor, c.magnitude, _unit(c.factor), r.episodes,
                        f"{r.success_rate:.4f}", f"{r.mean_return:.3f}",
                        f"{r.mean_steps_to_success:.2f}"])  # fmt: skip


def markdown(rows: list[Row], title: str) -> str:
    """Success per factor and magnitude, then nominal and the whole profiles."""
    by_factor: dict[str, list[Row]] = {}
    for r in rows:
        if r.condition.factor:
            by_factor.setdefault(r.condition.factor, []).append(r)
    n = rows[0].episodes if rows else 0
    lines = [f"# {title}", "", f"Success over {n} episodes per condition (the same seeds).", ""]
    lines += ["| condition | success | mean return |", "|---|---|---|"]
    for r in rows:
        if not r.condition.factor:
            lines.append(f"| {r.condition.name} | {100 * r.success_rate:.0f} % | "
                         f"{r.mean_return:.1f} |")  # fmt: skip
    width = max((len(v) for v in by_factor.values()), default=0)
    lines += ["", "| factor (unit) |" + " magnitude: success |" * width,
              "|---|" + "---|" * width]  # fmt: skip
    for factor, rs in by_factor.items():
        cells = [f"{r.condition.magnitude}: {100 * r.success_rate:.0f} %" for r in rs]
        cells += [""] * (width - len(cells))
        unit = _unit(factor)
        lines.append(f"| {factor} ({unit}) | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot(rows: list[Row], path: Path, title: str) -> None:
    from anthro_stack.plots import pyplot, save_figure

    plt = pyplot()
    from matplotlib.ticker import MaxNLocator

    nominal = next((r for r in rows if r.condition.name == "nominal"), None)
    by_factor: dict[str, list[Row]] = {}
    for r in rows:
        if r.condition.factor:
            by_factor.setdefault(r.condition.factor, []).append(r)
    cols = 5
    nrows = max(1, -(-len(by_factor) // cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(3.2 * cols, 2.4 * nrows), squeeze=False)
    for ax, (factor, rs) in zip(axes.flat, by_factor.items(), strict=False):
        f = FACTORS[factor.replace(".", "_", 1)]
        xs = [r.condition.magnitude for r in rs]
        ys = [r.success_rate for r in rs]
        if nominal is not None:
            if not isinstance(f.default, str):
                xs, ys = [f.default, *xs], [nominal.success_rate, *ys]
            ax.axhline(nominal.success_rate, color="0.6", ls="--", lw=1)
        numeric = not isinstance(f.default, str)
        order = np.argsort(np.asarray(xs, dtype=float)) if numeric else np.arange(len(xs))
        ax.plot([str(xs[i]) if isinstance(f.default, str) else xs[i] for i in order],
                [ys[i] for i in order], "o-")  # fmt: skip
        ax.set_title(factor, fontsize=9)
        ax.set_xlabel(f.metadata["unit"], fontsize=8)
        ax.set_ylim(-0.05, 1.05)
        ax.tick_params(labelsize=7)
        if numeric:
            ax.xaxis.set_major_locator(MaxNLocator(4))
    for ax in list(axes.flat)[len(by_factor) :]:
        ax.axis("off")
    profiles = [r for r in rows if r.condition.name.startswith("profile ")]
    note = ", ".join(f"{r.condition.name[8:]} {100 * r.success_rate:.0f} %" for r in profiles)
    fig.suptitle(f"{title} (dashed: nominal; whole profiles: {note or 'none'})", fontsize=10)
    save_figure(fig, path)


def write_report(rows: list[Row], out: Path, title: str) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "robustness.csv", out / "robustness.md", out / "robustness.png"]
    write_csv(rows, paths[0])
    text = markdown(rows, title)
    if (out / "worst_episode.png").is_file():
        text += (
            "\n## Worst episode\n\nThe worst of all these episodes (a failure before a success, "
            "then the lowest return; its condition in the title): each arm joint's commanded "
            "speed against its limit and the tracking error.\n\n"
            "![worst episode](worst_episode.png)\n"
        )
    with atomic_path(paths[1]) as tmp:
        Path(tmp).write_text(text)
    plot(rows, paths[2], title)
    return paths


def comparison(results: dict[str, list[Row]]) -> str:
    """Markdown: success of each policy (column) under each whole-profile condition (row),
    all on the same seeds."""
    names = list(results)
    conditions_ = [r.condition.name for r in next(iter(results.values())) if not r.condition.factor]
    n = next(iter(results.values()))[0].episodes
    lines = [f"Success (mean return) over {n} episodes, the same seeds for every cell.", "",
             "| condition | " + " | ".join(f"`{p}`" for p in names) + " |",
             "|---|" + "---|" * len(names)]  # fmt: skip
    for c in conditions_:
        cells = []
        for p in names:
            r = next(x for x in results[p] if x.condition.name == c)
            cells.append(f"{100 * r.success_rate:.0f} % ({r.mean_return:.1f})")
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
