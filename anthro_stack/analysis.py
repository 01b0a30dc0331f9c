"""Why a training run's policy fails where it fails: ``anthro-stack analyze --run RUN``.

Runs the checkpoint's acting policy deterministically on ``episodes`` evaluation seeds through
the same env path as training (the run's clip limit and action mode) and reports:

- success by region of the cube's start (a 2 x 2 grid over the task region) and by failure mode:
  ``untouched`` (the cube never moved 1 cm), ``short`` (moved, but ended farther from the goal than
  5 cm), ``lost`` (was within 5 cm of the goal at some step but not at the end);
- how often actions saturate (clipped to the action range or the clip limit) and how often the
  hand target is clamped to the workspace box, per step;
- the critic's scale against what happened: Q(o_0, g, a_0) against the discounted return G_0 of
  each episode (mean bias and correlation).

Writes ``analysis.csv`` (one row per episode) into the run folder and prints a summary.

``--rank-actions K`` (:func:`rank_actions`) asks whether the critic can tell a good action from
a bad one where it matters: at a few steps of a few episodes, the policy's own action and K - 1
random executable ones are each taken once, then the policy acts to the episode's end (the env
is deterministic per seed, so each branch's return is exact); the critic's Q of each candidate
is compared with the return its branch got (rank correlation per state, how often the critic's
favourite is the best branch, the spread of the returns). Rows go to ``ranking.csv``.
"""

from __future__ import annotations

import csv
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from anthro_stack.config import MAX_EPISODE_STEPS
from anthro_stack.fileio import atomic_path

DELTA = 0.05  # success distance [m] (the tasks' delta)


@dataclass(frozen=True)
class EpisodeAnalysis:
    seed: int
    success: bool
    mode: str  # "success", "untouched", "short", "lost"
    cube_x: float  # start [m]
    cube_y: float
    start_distance: float  # cube to goal at the start [m]
    final_distance: float
    saturated_fraction: float  # steps whose action was clipped
    clamped_fraction: float  # steps whose hand target was clamped to the workspace
    q0: float  # the critics' Q of the first step
    return0: float  # the discounted return the episode got


def failure_mode(cube: np.ndarray, goal: np.ndarray, success: bool) -> str:
    """``cube``: (T+1, 3) positions [m]; ``goal`` (3,)."""
    if success:
        return "success"
    if np.linalg.norm(cube - cube[0], axis=1).max() < 0.01:
        return "untouched"
    if (np.linalg.norm(cube - goal, axis=1) < DELTA).any():
        return "lost"
    return "short"


def analysis_file(run: Path, clip_limit: float | None = None, stem: str = "analysis") -> Path:
    """Where :func:`analyze_run` (``stem`` "analysis") or :func:`rank_actions` ("ranking")
    writes its rows: ``<stem>.csv`` in the run folder, or ``<stem>_clip<limit>.csv`` for a clip
    limit of the caller's."""
    name = f"{stem}.csv" if clip_limit is None else f"{stem}_clip{clip_limit:g}.csv"
    return Path(run) / name


def _write_rows(path: Path, rows: list[Any]) -> None:
    """Dataclass rows as a CSV, written atomically."""
    table = [asdict(x) for x in rows]
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, list(table[0]))
        writer.writeheader()
        writer.writerows(table)


def _discounted(rewards: np.ndarray, gamma: float) -> float:
    """The discounted return of a reward sequence from its first step."""
    return float(np.sum(rewards * gamma ** np.arange(len(rewards))))


def _load(run: Path, clip_limit: float | None) -> tuple[Any, Any, float, float, str]:
    """(env, agent, discount, clip limit, action mode) of ``run``'s checkpoint: the run's own
    env (observation option, randomization profile, action path), the limit its schedule had at
    the checkpoint's epoch unless ``clip_limit`` overrides it."""
    import gymnasium as gym

    from anthro_stack.config import check_clip_limit, from_dict
    from anthro_stack.envs import ENV_IDS
    from anthro_stack.envs.layout import observation_size
    from anthro_stack.rl.config import TrainConfig, discount, migrate_config
    from anthro_stack.rl.train import load_checkpoint, make_agent

    state = load_checkpoint(Path(run) / "checkpoint.pt")
    cfg = from_dict(TrainConfig, migrate_config(json.loads(state["config"])))
    epoch = int(state["epoch"])
    limit = check_clip_limit(
        cfg.schedule.limit(max(epoch - 1, 0)) if clip_limit is None else float(clip_limit)
    )
    env = gym.make(ENV_IDS[cfg.task], **cfg.env_kwargs())
    assert env.spec is not None and env.spec.max_episode_steps, "registered with a time limit"
    gamma = discount(cfg.ddpg, env.spec.max_episode_steps)
    agent = make_agent(cfg, observation_size(cfg.task, cfg.command_state), 3, 4, gamma)
    agent.load_state_dict(state["agent"])
    if cfg.schedule.mode == "clip":  # the actor acts bounded by the limit, as in training
        agent.set_action_limit(limit)
    return env, agent, gamma, limit, cfg.schedule.mode


def analyze_run(
    run: Path, episodes: int = 50, seed: int = 1_000_000, clip_limit: float | None = None
) -> list[EpisodeAnalysis]:
    """The analysis of ``run``'s checkpoint on ``episodes`` seeds from ``seed``, at the clip
    limit its schedule had at the checkpoint's epoch, or at ``clip_limit`` [m per step, or the
    scale in "scale" mode] if given: the same policy at another limit tells what the limit alone
    does. Rows go to ``analysis.csv`` (``analysis_clip<limit>.csv`` for an override)."""
    env, agent, gamma, limit, mode = _load(run, clip_limit)
    compute_reward = env.unwrapped.compute_reward
    out = []
    for i in range(episodes):
        s = seed + i
        obs, _ = env.reset(seed=s, options={"clip_limit": limit, "action_mode": mode})
        o0, g = obs["observation"], obs["desired_goal"]
        cubes, sat, clamp, ags = [obs["achieved_goal"]], 0, 0, []
        a0 = None
        info: dict[str, object] = {}
        for _ in range(MAX_EPISODE_STEPS):
            a = agent.act(obs["observation"], obs["desired_goal"])
            a0 = a if a0 is None else a0
            obs, _, _, _, info = env.step(a.astype(np.float32))
            cubes.append(obs["achieved_goal"])
            ags.append(obs["achieved_goal"])
            sat += bool(info["action_saturated"])
            clamp += bool(info["envelope_clamped"])
        cube = np.array(cubes)
        r = np.asarray(
            compute_reward(np.array(ags), np.tile(g, (MAX_EPISODE_STEPS, 1)), None), dtype=float
        )
        success = bool(info["is_success"])
        assert a0 is not None
        out.append(
            EpisodeAnalysis(
                seed=s,
                success=success,
                mode=failure_mode(cube, g, success),
                cube_x=float(cube[0, 0]),
                cube_y=float(cube[0, 1]),
                start_distance=float(np.linalg.norm(cube[0] - g)),
                final_distance=float(np.linalg.norm(cube[-1] - g)),
                saturated_fraction=sat / MAX_EPISODE_STEPS,
                clamped_fraction=clamp / MAX_EPISODE_STEPS,
                q0=float(agent.q_values(o0[None], g[None], a0[None])[0]),
                return0=_discounted(r, gamma),
            )
        )
    env.close()
    _write_rows(analysis_file(run, clip_limit), out)
    return out


def summarize(results: list[EpisodeAnalysis]) -> str:
    n = len(results)
    xs = np.array([r.cube_x for r in results])
    ys = np.array([r.cube_y for r in results])
    ok = np.array([r.success for r in results])
    lines = [f"{n} episodes: success {ok.mean():.2f}"]
    modes = {
        m: sum(r.mode == m for r in results) for m in ("success", "untouched", "short", "lost")
    }
    lines.append("by outcome: " + ", ".join(f"{m} {c}" for m, c in modes.items()))
    xm, ym = np.median(xs), np.median(ys)
    for name, sel in (
        (f"x < {xm:.2f}, y < {ym:.2f}", (xs < xm) & (ys < ym)),
        (f"x < {xm:.2f}, y >= {ym:.2f}", (xs < xm) & (ys >= ym)),
        (f"x >= {xm:.2f}, y < {ym:.2f}", (xs >= xm) & (ys < ym)),
        (f"x >= {xm:.2f}, y >= {ym:.2f}", (xs >= xm) & (ys >= ym)),
    ):
        if sel.any():
            lines.append(f"  cube start {name}: success {ok[sel].mean():.2f} ({sel.sum()} eps)")
    sat = np.mean([r.saturated_fraction for r in results])
    clamp = np.mean([r.clamped_fraction for r in results])
    lines.append(f"steps with a saturated action {sat:.3f}, with a clamped hand target {clamp:.3f}")
    q = np.array([r.q0 for r in results])
    g = np.array([r.return0 for r in results])
    corr = float(np.corrcoef(q, g)[0, 1]) if n > 2 and q.std() > 0 and g.std() > 0 else float("nan")
    lines.append(
        f"critic at the first step: mean Q {q.mean():.2f} against mean discounted return "
        f"{g.mean():.2f} (bias {np.mean(q - g):+.2f}, correlation {corr:.2f})"
    )
    return "\n".join(lines)


@dataclass(frozen=True)
class RankedAction:
    seed: int
    step: int  # the step of the episode where the branches start
    candidate: int  # 0: the policy's own action
    q: float  # the critics' Q of the candidate
    branch_return: float  # discounted return from that step, the candidate then the policy
    success: bool  # the branch ended with success


def _ranks(x: np.ndarray) -> np.ndarray:
    """Ranks of ``x`` from 0, ties sharing their mean rank."""
    order = np.argsort(x, kind="stable")
    ranks = np.empty(len(x))
    ranks[order] = np.arange(len(x), dtype=float)
    for v in np.unique(x):
        tied = x == v
        ranks[tied] = ranks[tied].mean()
    return ranks


def _spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's rank correlation (ties share ranks); NaN if either side is constant."""
    rx, ry = _ranks(x), _ranks(y)
    if rx.std() == 0 or ry.std() == 0:
        return float("nan")
    return float(np.corrcoef(rx, ry)[0, 1])


def rank_actions(
    run: Path,
    candidates: int = 8,
    episodes: int = 10,
    steps: tuple[int, ...] = (0, 25, 50, 100),
    seed: int = 1_000_000,
    clip_limit: float | None = None,
) -> list[RankedAction]:
    """The critic against exact branch returns (module docstring): at each of ``steps`` of
    ``episodes`` seeds from ``seed``, the policy's action and ``candidates - 1`` random ones
    (hand motion uniform within the clip limit in "clip" mode, within [-1, 1] in "scale" mode;
    the gripper uniform in [-1, 1]; drawn from a generator seeded by the episode's seed and the
    step). Writes ``ranking.csv`` into the run folder (``ranking_clip<limit>.csv`` for an
    override)."""
    if candidates < 2:
        raise ValueError(
            f"candidates must be >= 2 (the policy's action and another), got {candidates}"
        )
    env, agent, gamma, limit, mode = _load(run, clip_limit)
    assert env.spec is not None and env.spec.max_episode_steps
    horizon = int(env.spec.max_episode_steps)
    if any(not 0 <= t < horizon for t in steps):
        env.close()
        raise ValueError(f"steps must be in [0, {horizon}), got {list(steps)}")
    compute_reward = env.unwrapped.compute_reward
    reach = limit if mode == "clip" else 1.0
    options = {"clip_limit": limit, "action_mode": mode}
    out: list[RankedAction] = []
    for i in range(episodes):
        s = seed + i
        for t in steps:
            rng = np.random.default_rng([s, t])
            actions: list[np.ndarray] = []
            for k in range(candidates):
                obs, _ = env.reset(seed=s, options=options)
                for _ in range(t):  # the policy's own way to the branching state
                    obs, *_ = env.step(
                        agent.act(obs["observation"], obs["desired_goal"]).astype(np.float32)
                    )
                o, g = obs["observation"], obs["desired_goal"]
                if k == 0:
                    actions.append(agent.act(o, g))
                    for _ in range(candidates - 1):
                        hand = rng.uniform(-reach, reach, 3)
                        actions.append(np.r_[hand, rng.uniform(-1.0, 1.0)])
                    q = agent.q_values(
                        np.tile(o, (candidates, 1)), np.tile(g, (candidates, 1)), np.array(actions)
                    )
                a, ags = actions[k], []
                info: dict[str, object] = {}
                for _ in range(t, horizon):
                    obs, _, _, _, info = env.step(np.asarray(a, np.float32))
                    ags.append(obs["achieved_goal"])
                    a = agent.act(obs["observation"], obs["desired_goal"])
                r = np.asarray(
                    compute_reward(np.array(ags), np.tile(g, (len(ags), 1)), None), dtype=float
                )
                out.append(
                    RankedAction(
                        seed=s,
                        step=t,
                        candidate=k,
                        q=float(q[k]),
                        branch_return=_discounted(r, gamma),
                        success=bool(info["is_success"]),
                    )
                )
    env.close()
    _write_rows(analysis_file(run, clip_limit, "ranking"), out)
    return out


def summarize_ranking(rows: list[RankedAction]) -> str:
    """Per step (then over all steps), means over the branching states of: the rank
    correlation of Q and the branch returns; how often the critic's favourite is a best branch
    (ties count), against what a uniformly random pick gets; how often the critic rates the
    policy's own action above a random candidate, and how often that candidate's branch did at
    least as well as the policy's (ties count half); the branches' success, the policy's action
    against the random ones; the spread of the returns."""
    groups: dict[tuple[int, int], list[RankedAction]] = {}
    for r in rows:
        groups.setdefault((r.seed, r.step), []).append(r)
    per: list[tuple[int, dict[str, float]]] = []
    for (_, step), g in groups.items():
        g = sorted(g, key=lambda x: x.candidate)
        q = np.array([x.q for x in g])
        ret = np.array([x.branch_return for x in g])
        best = ret >= ret.max() - 1e-9
        others = ret[1:]
        per.append(
            (
                step,
                {
                    "rho": _spearman(q, ret),
                    "favourite": float(best[int(np.argmax(q))]),
                    "chance": float(best.mean()),
                    "q_prefers_policy": float(np.mean(q[1:] < q[0])),
                    "random_as_good": float(
                        np.mean((others > ret[0]) + 0.5 * (np.abs(others - ret[0]) < 1e-9))
                    ),
                    "success_policy": float(g[0].success),
                    "success_random": float(np.mean([x.success for x in g[1:]])),
                    "spread": float(ret.max() - ret.min()),
                },
            )
        )
    k = len(rows) // max(len(groups), 1)
    lines = [
        f"{len(groups)} branching states x {k} candidates (the policy's action + {k - 1} random):"
    ]
    for step in [*sorted({p[0] for p in per}), -1]:
        sel = [p[1] for p in per if step == -1 or p[0] == step]

        def mean(key: str, sel: list[dict[str, float]] = sel) -> float:
            values = np.array([d[key] for d in sel])  # NaN: a state with equal returns
            return (
                float(values[np.isfinite(values)].mean()) if np.isfinite(values).any() else np.nan
            )

        name = "all steps" if step == -1 else f"step {step}"
        lines.append(
            f"  {name}: rank correlation of Q and return {mean('rho'):+.2f}; the critic's "
            f"favourite is a best branch in {mean('favourite'):.2f} (a random pick: "
            f"{mean('chance'):.2f}); it rates the policy's action above a random one in "
            f"{mean('q_prefers_policy'):.2f}, yet the random one did as well or better in "
            f"{mean('random_as_good'):.2f}; success after the policy's action "
            f"{mean('success_policy'):.2f}, after a random one {mean('success_random'):.2f}; "
            f"return spread {mean('spread'):.1f}"
        )
    return "\n".join(lines)
