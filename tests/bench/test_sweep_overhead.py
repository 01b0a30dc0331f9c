"""bench sweep: the figure it reports leaves out each run's first epoch, and it runs end to end."""

from __future__ import annotations

from pathlib import Path

import pytest

from anthro_stack.bench.sweep_overhead import epoch_seconds, main, measure


def test_epoch_seconds_is_the_median_after_the_warm_up_epoch():
    rows = [{"wall_s": 100.0}, {"wall_s": 60.0}, {"wall_s": 80.0}, {"wall_s": 70.0}]
    assert epoch_seconds(rows) == 70.0
    with pytest.raises(ValueError, match="at least 2 epochs"):
        epoch_seconds(rows[:1])


def test_bad_arguments_are_refused(capsys):
    for argv in (["--epochs", "1"], ["--trials", "0"]):
        with pytest.raises(SystemExit):
            main(argv)
        assert "must be >= " in capsys.readouterr().err


@pytest.mark.slow
def test_measure_a_shrunk_preset_alone_and_swept(tmp_path: Path):
    from tests.test_runs import SHRUNK

    config = tmp_path / "push_shrunk.toml"
    config.write_text(SHRUNK.format(noise=0.1))
    got = measure(config, epochs=2, trials=2, datasets=tmp_path, report=lambda _: None)
    assert got["alone"] > 0
    assert sorted(got["swept"]) == ["push_shrunk_s0", "push_shrunk_s1"]
    assert all(s > 0 for s in got["swept"].values())
