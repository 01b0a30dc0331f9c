"""deploy end to end on PyBullet and over CAN to the mock rig (kept short)."""

from __future__ import annotations

import numpy as np
import pytest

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


def test_stream_smoothness_of_a_known_stream():
    """Constant acceleration a: RMS acceleration a, RMS jerk 0; a limit of exactly a puts every
    tick at a limit."""
    from anthro_stack.deploy import stream_smoothness
    from anthro_stack.types import JointCommand

    dt, acc = 0.01, 2.0
    t = np.arange(50) * dt
    cmds = [JointCommand(np.full(8, 0.5 * acc * ti**2), np.zeros(8), np.zeros(8), ti) for ti in t]
    big = np.full(8, 1e3)
    rms_a, rms_j, at = stream_smoothness(cmds, big, big, big, dt)
    assert rms_a == pytest.approx(acc, rel=1e-6) and rms_j == pytest.approx(0.0, abs=1e-6)
    assert at == 0.0
    assert stream_smoothness(cmds, big, np.full(8, acc), big, dt)[2] == 1.0


def test_eval_reports_return_and_steps_for_the_expert(capsys):
    from anthro_stack import deploy

    result = deploy.run("push", "expert", 1, 4_000_000, progress=False)
    m = result.summary()
    assert m["success_rate"] == 1.0
    # sparse -1/0 reward: the return counts the steps the cube was off the goal
    assert -150 <= m["mean_return"] <= -m["mean_steps_to_success"] + 1
    assert m["rms_acceleration"] > 0 and 0 <= m["at_limit_fraction"] <= 1
