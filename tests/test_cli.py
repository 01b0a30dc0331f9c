"""The CLI entry point: help, the joint table, errors and exit codes."""

from __future__ import annotations

import pytest

from anthro_stack.cli import main


def test_help_lists_subcommands(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for sub in ("model", "bench", "demo"):
        assert sub in out


def test_model_prints_joint_table(capsys):
    assert main(["model"]) == 0
    out = capsys.readouterr().out
    assert "shoulder_flexion" in out and "hand" in out and "effort" in out


def test_unknown_subcommand_fails():
    with pytest.raises(SystemExit) as exc:
        main(["no-such-command"])
    assert exc.value.code != 0
