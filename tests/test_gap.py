"""Each cause's share of the gap to the paper's figures, on fake runs."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from anthro_stack.cli import main
from anthro_stack.gap import PAPER, apportion, load_causes, table, window
from anthro_stack.tomlio import ConfigError
from tests.test_plots import fake_run

PUSH_75 = PAPER[0]


def _causes(tmp_path: Path, body: str) -> Path:
    f = tmp_path / "causes.toml"
    f.write_text(body)
    return f


def test_a_window_needs_every_epoch_and_its_error_is_at_least_the_binomial_one(tmp_path: Path):
    flat = fake_run(tmp_path / "flat_s0", [0.2] * 120)
    m, se = window(flat, PUSH_75.lo, PUSH_75.hi)
    assert m == pytest.approx(0.2)
    assert se == pytest.approx(math.sqrt(0.2 * 0.8 / (50 * 10)))  # no spread: binomial
    swinging = fake_run(tmp_path / "swing_s0", [0.0, 0.4] * 60)
    m, se = window(swinging, PUSH_75.lo, PUSH_75.hi)
    assert m == pytest.approx(0.2) and se > 0.06  # the epochs' own spread dominates
    short = fake_run(tmp_path / "short_s0", [0.2] * 70)
    assert all(math.isnan(x) for x in window(short, PUSH_75.lo, PUSH_75.hi))


def test_a_cause_is_its_change_over_the_base_runs_gap_to_the_paper(tmp_path: Path):
    fake_run(tmp_path / "base_s0", [0.1] * 120)
    fake_run(tmp_path / "better_s0", [0.1] * 60 + [0.5] * 60)
    fake_run(tmp_path / "place_s0", [0.0] * 120)
    f = _causes(
        tmp_path,
        """
[[cause]]
name = "x"
change = "the one change"
task = "push"
base = "base_s0"
changed = "better_s0"

[[cause]]
name = "y"
task = "pick_and_place"
base = "place_s0"
changed = "place_s0"
""",
    )
    shares = apportion(load_causes(f))
    assert [(s.claim.task, s.cause.name) for s in shares] == [
        ("push", "x"),
        ("push", "x"),
        ("pick_and_place", "y"),
    ]
    x75 = shares[0]
    assert (x75.base, x75.changed) == pytest.approx((0.1, 0.5))
    assert x75.share == pytest.approx(0.4 / 0.8) and x75.resolved
    assert not shares[2].resolved and shares[2].share == 0.0
    text = table(shares)
    assert "| x | the one change | 0.100 | 0.500 | +0.400 ± " in text and "| +50% |" in text
    assert "(within 2 se)" in text.split("Pick-and-Place")[1]


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('[[cause]]\nname="x"\ntask="push"\nbase="a_s0"\nchanged="a_s0"\nseed=1\n', "seed"),
        ('[[cause]]\nname="x"\ntask="reach"\nbase="a_s0"\nchanged="a_s0"\n', "task='reach'"),
        ('[[cause]]\nname="x"\ntask="push"\nbase="a_s0"\nchanged="gone_s0"\n', "no such run"),
        ('[[cause]]\nname="x"\ntask="push"\nbase="a_s0"\n', "cause\\[0\\].changed"),
        ('[paper]\npush = 0.5\n', "unknown key\\(s\\) paper"),
        ("cause = 3\n", "cause must be an array"),
        ("", "missing key\\(s\\) cause"),
        ("cause = []\n", "no \\[\\[cause\\]\\] table"),
    ],
)
def test_a_bad_causes_file_is_refused_in_one_line_naming_the_key(tmp_path, body, message):
    fake_run(tmp_path / "a_s0", [0.0] * 10)
    with pytest.raises(ConfigError, match=message):
        load_causes(_causes(tmp_path, body))


def test_cli_prints_the_shares_and_takes_runs_or_causes(tmp_path: Path, capsys):
    fake_run(tmp_path / "a_s0", [0.2] * 120)
    f = _causes(tmp_path, '[[cause]]\nname="z"\ntask="push"\nbase="a_s0"\nchanged="a_s0"\n')
    assert main(["claims", "--causes", str(f)]) == 0
    assert "| z |  | 0.200 | 0.200 | +0.000 ± " in capsys.readouterr().out
    for argv in ([str(tmp_path / "a_s0"), "--causes", str(f)], []):  # both, neither
        with pytest.raises(SystemExit) as exc:
            main(["claims", *argv])
        assert exc.value.code == 2
    with pytest.raises(SystemExit, match="--per-seed is for run folders"):
        main(["claims", "--causes", str(f), "--per-seed"])
    figure = tmp_path / "shares.png"
    assert main(["claims", "--causes", str(f), "--figure", str(figure)]) == 0
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(SystemExit, match="give --causes"):
        main(["claims", str(tmp_path / "a_s0"), "--figure", str(figure)])


def test_the_committed_causes_file_loads():
    causes = load_causes(Path(__file__).parents[1] / "docs/results/causes.toml")
    assert {c.task for c in causes} == {"push", "pick_and_place"}
