"""deploy end to end on PyBullet and over CAN to the mock rig (kept short)."""

from __future__ import annotations

from anthro_stack import deploy
from anthro_stack.cli import main


def test_deploy_expert_on_pybullet_writes_gif_and_plot(tmp_path, capsys):
    gif, png = tmp_path / "a.gif", tmp_path / "a.png"
    assert (
        main(
            [
                "deploy",
                "--policy",
                "expert",
                "--episodes",
                "1",
                "--seed",
                "1000",
                "--record",
                str(gif),
                "--plot",
                str(png),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "success 1/1" in out
    assert gif.stat().st_size > 10_000 and png.stat().st_size > 10_000


def test_deploy_over_can_to_the_mock_rig():
    r = deploy.run_can(
        "push", "expert", 1, 1000, max_steps=24, progress=False, channel="test_deploy_can"
    )
    assert r.seeds == [1000]
    assert set(r.statuses) <= {"OK", "CLAMPED"}, r.statuses
    assert sum(r.statuses.values()) == 24 * 20
    assert not r.faults
