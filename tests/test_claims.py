"""The paper's Fig. 3 claims measured on run folders."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from anthro_stack.claims import measure, seed_claims, table
from anthro_stack.cli import main
from anthro_stack.plots import find_runs
from tests.test_plots import fake_run


def test_one_run_figures_at_the_checkpoints_first_epochs_and_spread(tmp_path: Path):
    # 120 epochs: 0.1 until epoch 29, then 0.2 (never above it) until 99; after the clip
    # change 0.6 and 0.4 alternating
    rates = [0.1] * 30 + [0.2] * 70 + [0.6, 0.4] * 10
    rates[25] = 0.3  # one evaluation above 0.2 inside the window that ends at 25
    c = seed_claims(fake_run(tmp_path / "push_paper_s0", rates))
    assert c.epochs == 120
    assert c.at[0] == pytest.approx((0.1 * 4 + 0.3) / 5)  # epochs 21-25
    assert c.at[1:] == pytest.approx((0.2, 0.2, 0.2))
    assert c.after_change == pytest.approx(0.5)
    assert c.first_02 == 25  # strictly above: the 0.2 plateau does not count
    assert c.first_05 == 100
    assert c.spread == pytest.approx((0.0, 0.1, 0.1))
    assert c.sampling[0] == pytest.approx(math.sqrt(0.2 * 0.8 / 50))
    assert c.sampling[1] == pytest.approx(math.sqrt(0.25 / 50))


def test_a_short_run_has_no_figures_past_its_end(tmp_path: Path):
    c = seed_claims(fake_run(tmp_path / "short_s0", [0.0] * 30))
    assert np.isfinite(c.at[0]) and not any(np.isfinite(c.at[1:]))
    assert math.isnan(c.after_change) and math.isnan(c.first_02)
    assert all(math.isnan(s) for s in c.spread)


def test_seeds_are_grouped_by_median_and_a_seed_short_of_a_window_leaves_it_empty(
    tmp_path: Path,
):
    a = fake_run(tmp_path / "cfg_s0", [0.1] * 60)
    b = fake_run(tmp_path / "cfg_s1", [0.3] * 60)
    c = fake_run(tmp_path / "cfg_s2", [0.5] * 40)
    (row,) = measure([a, b, c])
    assert (row.name, row.seeds, row.epochs) == ("cfg", 3, 40)
    assert row.at[0] == pytest.approx(0.3)  # median of 0.1, 0.3, 0.5
    assert math.isnan(row.at[1])  # seed 2 stopped at 40: no median of two seeds named three
    assert math.isnan(row.first_02[0]) and row.first_02[1:] == (0.0, 0.0)
    per_seed = measure([a, b, c], per_seed=True)
    assert [r.name for r in per_seed] == ["cfg_s0", "cfg_s1", "cfg_s2"]
    text = table([row])
    assert "| cfg | 3 | 40 | 0.30 | - |" in text and "never / 0 / 0" in text


def test_cli_writes_the_table_of_a_sweep_folder(tmp_path: Path, capsys):
    fake_run(tmp_path / "sweep" / "a_s0", [0.0] * 10 + [0.6] * 20)
    fake_run(tmp_path / "sweep" / "b_s0", [0.0] * 30)
    out = tmp_path / "claims.md"
    assert main(["claims", str(tmp_path / "sweep"), "--out", str(out)]) == 0
    text = out.read_text()
    assert text in capsys.readouterr().out
    assert "| a | 1 | 30 | 0.60 |" in text and "| 10 | 10 |" in text
    assert "| b | 1 | 30 | 0.00 |" in text and "never | never" in text


def test_a_folder_without_runs_is_named(tmp_path: Path):
    with pytest.raises(FileNotFoundError, match=r"empty has no progress\.csv"):
        find_runs([tmp_path / "empty"])


def test_copied_progress_files_count_as_runs(tmp_path: Path):
    """The ``docs/results/*.csv`` copies: ``<config>_s<seed>.csv`` beside their runs' names."""
    run = fake_run(tmp_path / "cfg_s4", [0.0, 0.3])
    copy = tmp_path / "docs" / "cfg_s5.csv"
    copy.parent.mkdir()
    copy.write_bytes((run / "progress.csv").read_bytes())
    (row,) = measure(find_runs([run, copy]))
    assert (row.name, row.seeds, row.first_02) == ("cfg", 2, (1.0, 1.0))
