"""anthro-stack analyze on a real (tiny) run: per-episode rows and a summary."""

from __future__ import annotations

import csv
import shutil
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from anthro_stack.analysis import analyze_run, failure_mode, summarize
from anthro_stack.envs import make
from anthro_stack.rl.config import DDPGConfig, LoopConfig, TrainConfig
from anthro_stack.rl.train import train


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A real run with an untrained 16-unit policy (no epochs): what analyze reads."""
    cfg = TrainConfig(
        ddpg=DDPGConfig(hidden=16, layers=1, batch_size=8),
        loop=LoopConfig(epochs=0, eval_episodes=0),
    )
    run = tmp_path_factory.mktemp("tiny") / "run"
    train(cfg, partial(make, "AnthroPush-v0"), run, seed=0, progress=False)
    return run


def _copy_of(run: Path, tmp_path: Path) -> Path:
    """Each test its own copy (analyze writes its rows into the run folder)."""
    return Path(shutil.copytree(run, tmp_path / "run"))


def test_failure_modes():
    goal = np.array([0.3, 0.0, 0.025])
    still = np.tile([0.4, 0.0, 0.025], (5, 1))
    assert failure_mode(still, goal, False) == "untouched"
    moved = still + np.linspace(0, 0.03, 5)[:, None] * [1, 0, 0]
    assert failure_mode(moved, goal, False) == "short"
    passed = np.vstack([still[:2], [[0.31, 0.0, 0.025]], [[0.45, 0.0, 0.025]]])
    assert failure_mode(passed, goal, False) == "lost"
    assert failure_mode(still, goal, True) == "success"


def test_analyze_a_run(tiny_run, tmp_path):
    run = _copy_of(tiny_run, tmp_path)
    results = analyze_run(run, episodes=2)
    assert len(results) == 2 and all(np.isfinite(r.q0) and r.return0 <= 0 for r in results)
    with open(run / "analysis.csv") as f:
        assert len(list(csv.DictReader(f))) == 2
    text = summarize(results)
    assert "success" in text and "critic at the first step" in text


def test_analyze_at_another_clip_limit(tiny_run, tmp_path):
    """The same checkpoint at a limit of the caller's: its own rows file; a limit outside
    (0, 1] is refused naming it."""
    run = _copy_of(tiny_run, tmp_path)
    tight = analyze_run(run, episodes=1, clip_limit=0.01)
    wide = analyze_run(run, episodes=1, clip_limit=1.0)
    assert (run / "analysis_clip0.01.csv").is_file() and (run / "analysis_clip1.csv").is_file()
    assert not (run / "analysis.csv").exists()
    # the same policy and seed, only the limit differs: 1 m steps push the hand target to the
    # workspace box, 1 cm steps do not
    assert tight[0].clamped_fraction < wide[0].clamped_fraction
    assert tight[0].q0 == wide[0].q0  # the critic of the same first action
    with pytest.raises(ValueError, match="clip limit"):
        analyze_run(run, episodes=1, clip_limit=1.5)


def test_rank_actions_branches_exactly(tiny_run, tmp_path):
    """Each branch is the candidate then the policy: the policy's own candidate (0) at step 0
    replays the plain episode, so its return is the episode's; every branch has its row."""
    from anthro_stack.analysis import rank_actions, summarize_ranking

    run = _copy_of(tiny_run, tmp_path)
    plain = analyze_run(run, episodes=1)
    rows = rank_actions(run, candidates=3, episodes=1, steps=(0, 140))
    assert len(rows) == 6 and (run / "ranking.csv").is_file()
    own = next(r for r in rows if r.step == 0 and r.candidate == 0)
    assert own.branch_return == pytest.approx(plain[0].return0)
    assert own.q == pytest.approx(plain[0].q0, rel=1e-5)
    assert len({r.q for r in rows if r.step == 0}) == 3  # three different actions
    assert "rank correlation" in summarize_ranking(rows)
    from anthro_stack.analysis import _spearman

    # ties share their rank: equal returns are not ranked by their order
    assert _spearman(np.array([1.0, 2.0, 2.0, 3.0]), np.array([0.0, 5.0, 5.0, 9.0])) == 1.0
    assert _spearman(np.array([1.0, 2.0, 3.0]), np.array([3.0, 2.0, 1.0])) == -1.0
    with pytest.raises(ValueError, match="steps must be in"):
        rank_actions(run, candidates=2, episodes=1, steps=(150,))
