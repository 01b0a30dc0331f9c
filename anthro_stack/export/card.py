"""Model cards: what a policy is, how it was made, and what it measured."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from anthro_stack.config import MAX_EPISODE_STEPS
from anthro_stack.fileio import write_bytes_atomic


def write_model_card(
    folder: Path,
    meta: dict[str, Any],
    seeds: list[int],
    successes: list[bool],
    eval_command: str,
    eval_commit: str | None = None,
    summary: dict[str, float] | None = None,
    expert_summary: dict[str, float] | None = None,
) -> Path:
    """``MODEL_CARD.md`` in ``folder`` from the policy metadata and a measured evaluation
    (``eval_commit``: the code the evaluation ran on, when known; ``summary`` and
    ``expert_summary``: :meth:`anthro_stack.deploy.DeployResult.summary` of the policy and of
    the scripted expert on the same seeds)."""
    tr = meta.get("training", {})
    cfg = tr.get("config", {})
    rate = 100.0 * sum(successes) / max(len(successes), 1)
    env_id = "AnthroPush-v0" if meta["task"] == "push" else "AnthroPickAndPlace-v0"
    lines = [
        f"# Policy: {meta['task']}",
        "",
        f"{_describe(meta)} for `{env_id}`, "
        "exported with its normalizer folded in (`policy.onnx`, `policy.pt`; weights and "
        "metadata in `policy.safetensors` and `policy.json`).",
        "",
        f"Robot: `{meta['robot']['name']}` (`controllers/robots/{meta['robot']['name']}.toml`; "
        f"joint table SHA-256 `{meta['robot']['joints_sha256'][:12]}`, which the runtime checks).",
        "",
        "## Measured",
        f"- success rate: **{rate:.1f} %** ({sum(successes)} of {len(successes)} episodes), "
        "success = cube within 5 cm of the goal at the end of the "
        f"{MAX_EPISODE_STEPS}-step episode",
        f"- evaluation seeds: {seeds[0]} .. {seeds[-1]} (consecutive)",
        f"- command: `{eval_command}`",
        *([f"- evaluated at commit `{eval_commit}`"] if eval_commit else []),
        *_comparison(summary, expert_summary),
        "",
        "## Made by",
        f"- training run: `{tr.get('run')}`, seed {tr.get('seed')}, {tr.get('epochs')} epochs, "
        f"{tr.get('env_steps')} env steps, wall clock {tr.get('wall_clock', 'see progress.csv')}",
        f"- command: `{tr.get('command', 'see docs/results')}`",
        f"- commit: `{tr.get('commit', 'unknown')}`",
        f"- training config SHA-256: `{tr.get('config_sha256')}`; demo mode "
        f"`{cfg.get('demo', {}).get('mode')}`, clip schedule {cfg.get('schedule')}",
        "",
        "## Interface",
        f"- input: `concat(observation, desired_goal)`, {meta['network']['input_size']} float32 "
        "values in SI units (layout in `policy.json` -> `layout`)",
        f"- output: `[dx, dy, dz, dgrip]` in [-1, 1], times the clip limit "
        f"{meta['action']['clip_limit']} m per policy step",
        f"- rates: {json.dumps(meta['rates'])}",
        "",
        *_worst_episode(Path(folder)),
        *_robustness(Path(folder)),
        "## Limits",
        *_training_conditions(cfg),
        *(f"- {note}" for note in tr.get("notes", [])),
        "",
    ]
    path = Path(folder) / "MODEL_CARD.md"
    write_bytes_atomic(path, "\n".join(lines).encode())
    return path


def _training_conditions(cfg: dict[str, Any]) -> list[str]:
    profile = cfg.get("randomization", {}).get("profile", "nominal")
    if profile == "nominal":
        return ["- trained in simulation only (PyBullet), nominal: one cube size and mass, exact "
                "joint states and cube pose, PyBullet position motors"]  # fmt: skip
    return [f"- trained in simulation only (PyBullet) under the randomization profile "
            f"`{profile}` (controllers/randomization/{profile}.toml)"]  # fmt: skip


def _worst_episode(folder: Path) -> list[str]:
    """The evaluation's worst episode, if ``anthro-stack eval --write-card`` plotted one here."""
    if not (folder / "worst_episode.png").is_file():
        return []
    return [
        "## Worst episode", "",
        "The evaluation's worst episode (a failure before a success, then the lowest return): "
        "each arm joint's commanded speed against its limit, every tick, and the tracking error "
        "(commanded minus measured) after every policy step.", "",
        "![worst episode](worst_episode.png)", "",
    ]  # fmt: skip


def _robustness(folder: Path) -> list[str]:
    """The robustness report's summary table, if ``anthro-stack robustness`` wrote one here."""
    report = folder / "robustness" / "robustness.md"
    if not report.is_file():
        return []
    lines = report.read_text().splitlines()
    header = "| condition | success | mean return |"
    if header not in lines:
        return []
    start = lines.index(header)
    end = next((i for i in range(start, len(lines)) if not lines[i]), len(lines))
    intro = [ln for ln in lines[:start] if ln.startswith("Success over")]
    return ["## Robustness", "", "`anthro-stack robustness` on this policy (every factor alone "
            "in `robustness/robustness.md` and `.png`):", "", *intro, "",
            *lines[start:end], ""]  # fmt: skip


def _describe(meta: dict[str, Any]) -> str:
    kind = meta["network"].get("kind", "mlp")
    cfg = meta.get("training", {}).get("config", {})
    method = cfg.get("finetune", {}).get("method", "none")
    if kind == "mlp" and method == "awr":
        return (
            "Behaviour-cloned actor fine-tuned by advantage-weighted regression on its "
            "buffers (TD3 critics + HER)"
        )
    return {
        "mlp": "DDPG + HER actor",
        "residual": "Behaviour-cloned actor plus a bounded RL residual (TD3 + HER)",
        "ibrl": "IBRL policy (frozen behaviour-cloned proposal, RL actor, critic choosing)",
    }.get(kind, kind)


def _comparison(summary: dict[str, float] | None, expert: dict[str, float] | None) -> list[str]:
    if summary is None:
        return []
    rows = [
        ("success rate", "success_rate", "{:.3f}"),
        ("mean episode return", "mean_return", "{:.2f}"),
        ("mean steps to success", "mean_steps_to_success", "{:.1f}"),
        ("RMS commanded joint acceleration [rad/s²]", "rms_acceleration", "{:.3f}"),
        ("RMS commanded joint jerk [rad/s³]", "rms_jerk", "{:.2f}"),
        ("fraction of ticks at a limit", "at_limit_fraction", "{:.4f}"),
    ]
    out = ["", "| on the same seeds | this policy | scripted expert |", "|---|---|---|"]
    for label, key, fmt in rows:
        theirs = fmt.format(expert[key]) if expert is not None else "-"
        out.append(f"| {label} | {fmt.format(summary[key])} | {theirs} |")
    return out
