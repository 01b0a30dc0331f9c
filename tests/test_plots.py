"""Learning-curve plots from run folders."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from anthro_stack.plots import group_runs, plot_curves, read_curve


def fake_run(folder: Path, rates: list[float], pretrain: float | None = None) -> Path:
    folder.mkdir(parents=True)
    with open(folder / "progress.csv", "w", newline="") as f:
        w = csv.DictWriter(f, ("epoch", "success_rate", "q_mean"))
        w.writeheader()
        for i, r in enumerate(rates):
            w.writerow({"epoch": i, "success_rate": r, "q_mean": -10.0 * r})
    if pretrain is not None:
        (folder / "pretrain.json").write_text(json.dumps({"success_rate": pretrain}))
    return folder


def test_curves_group_seeds_and_start_with_the_pretraining(tmp_path: Path):
    a = fake_run(tmp_path / "cfg_s0", [0.5, 0.7], pretrain=0.4)
    b = fake_run(tmp_path / "cfg_s1", [0.6, 0.9, 0.95])
    assert group_runs([a, b]) == {"cfg": [a, b]}
    c = read_curve(a)
    np.testing.assert_array_equal(c["epoch"], [-1, 0, 1])
    np.testing.assert_array_equal(c["success_rate"], [0.4, 0.5, 0.7])
    out = tmp_path / "fig.png"
    plot_curves([a, b], out)
    assert out.stat().st_size > 10_000


def test_curves_of_another_column_have_no_pretraining_point(tmp_path: Path):
    a = fake_run(tmp_path / "cfg_s0", [0.5, 0.7], pretrain=0.4)
    c = read_curve(a, "q_mean")
    np.testing.assert_array_equal(c["epoch"], [0, 1])
    np.testing.assert_array_equal(c["q_mean"], [-5.0, -7.0])
    out = tmp_path / "q.png"
    plot_curves([a], out, title="mean Q", metric="q_mean")
    assert out.stat().st_size > 10_000
    with pytest.raises(ValueError, match=r"no column 'q_man'.*valid: epoch, q_mean"):
        read_curve(a, "q_man")
