"""The CLI entry point: help, the joint table, errors and exit codes."""

from __future__ import annotations

import pytest

from anthro_stack.cli import main


def test_help_lists_subcommands(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for sub in (
        "model",
        "bench",
        "collect-expert",
        "train",
        "deploy",
        "eval",
        "package",
        "export",
        "info",
    ):
        assert sub in out


def test_model_prints_joint_table(capsys):
    assert main(["model"]) == 0
    out = capsys.readouterr().out
    assert "shoulder_flexion" in out and "hand" in out and "effort" in out


def test_unknown_subcommand_fails():
    with pytest.raises(SystemExit) as exc:
        main(["no-such-command"])
    assert exc.value.code != 0


def test_deploy_with_a_missing_policy_fails_with_a_clear_error(capsys, tmp_path):
    assert main(["deploy", "--policy", str(tmp_path / "nope"), "--episodes", "1"]) == 2
    assert "no policy.onnx" in capsys.readouterr().err


def test_bad_episode_count_is_refused(capsys):
    assert main(["deploy", "--policy", "expert", "--episodes", "0"]) == 2
    assert "--episodes must be >= 1" in capsys.readouterr().err


def test_train_refuses_an_existing_run(capsys, tmp_path):
    (tmp_path / "checkpoint.pt").write_bytes(b"x")
    cfg = "controllers/training/push_paper_no_expert.toml"
    assert main(["train", "--config", cfg, "--out", str(tmp_path)]) == 2
    assert "--resume" in capsys.readouterr().err


def test_train_overrides_reach_the_run_config(monkeypatch, tmp_path):
    seen = []
    monkeypatch.setattr("anthro_stack.runs.train_run", lambda cfg, *a, **k: seen.append(cfg))
    cfg = "controllers/training/push_paper_no_expert.toml"
    args = ["--config", cfg, "--out", str(tmp_path), "--epochs", "3"]
    overrides = ["--collector", "process", "--precision", "bf16", "--workers", "2"]
    assert main(["train", *args, *overrides]) == 0
    loop = seen[0].loop
    assert (loop.epochs, loop.collector, seen[0].ddpg.precision, loop.workers) == (
        3, "process", "bf16", 2,
    )  # fmt: skip
    assert main(["train", *args]) == 0
    assert (seen[1].loop.collector, seen[1].ddpg.precision, seen[1].loop.workers) == (
        "serial", "fp32", 1,
    )  # fmt: skip


def test_info_lists_presets_and_policies(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert "push_paper" in out and "shipped policies" in out


def test_the_default_policy_of_each_task_is_shipped_and_trained_under_realistic():
    import json
    from pathlib import Path

    from anthro_stack.cli_commands import _default_policy

    for task in ("push", "pick_and_place"):
        folder = Path(_default_policy(task))
        meta = json.loads((folder / "policy.json").read_text())
        assert meta["task"] == task
        profile = meta["training"]["config"]["randomization"]["profile"]
        assert profile == "realistic", (folder, profile)


def test_git_commit_is_a_short_hash_or_none():
    import re

    from anthro_stack.cli_commands import _git_commit

    commit = _git_commit()
    assert commit is None or re.fullmatch(r"[0-9a-f]{7,40}(\+changes|\+unknown)?", commit)
