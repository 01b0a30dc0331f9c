"""anthro-stack sweep on a local Ray: configs x seeds, a killed trial is retried and resumes."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from anthro_stack.runs import SweepCluster, parse_seeds, plan_trials, read_rows, sweep

SHRUNK = """
task = "push"
[ddpg]
hidden = 32
layers = 1
batch_size = 32
[exploration]
noise_std = {noise}
[her]
buffer_episodes = 50
[loop]
epochs = 4
episodes_per_epoch = 2
episodes_per_update = 2
gradient_steps = 2
eval_episodes = 1
[schedule]
limits = [0.1]
starts = [0]
"""


def test_parse_seeds():
    assert parse_seeds("0-2") == [0, 1, 2]
    assert parse_seeds("0,3,5") == [0, 3, 5]
    assert parse_seeds("0-1,4") == [0, 1, 4]
    for bad in ("a", "3-1", "1,1", ""):
        with pytest.raises(ValueError, match="--seeds"):
            parse_seeds(bad)


def test_trials_are_named_like_runs_the_plot_groups(tmp_path: Path):
    trials = plan_trials([Path("x/push_a.toml"), Path("y/push_b.toml")], [0, 1], tmp_path)
    assert [t.name for t in trials] == ["push_a_s0", "push_a_s1", "push_b_s0", "push_b_s1"]
    with pytest.raises(ValueError, match="share a name"):
        plan_trials([Path("x/a.toml"), Path("y/a.toml")], [0], tmp_path)


def test_sweep_completes_with_a_killed_trial_and_no_duplicate_epochs(tmp_path: Path):
    configs = []
    for name, noise in (("push_shrunk_a", 0.1), ("push_shrunk_b", 0.3)):
        path = tmp_path / f"{name}.toml"
        path.write_text(SHRUNK.format(noise=noise))
        configs.append(path)
    out = tmp_path / "sweep"
    victim = out / "push_shrunk_a_s1"
    killed: list[int] = []

    def kill_mid_run() -> None:  # SIGKILL the trial's worker once its first epoch is committed
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and not killed:
            log = victim / "attempts.log"
            if log.is_file() and len(read_rows(victim)) == 1:
                pid = int(log.read_text().split()[2])
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.02)

    watcher = threading.Thread(target=kill_mid_run, daemon=True)
    watcher.start()
    lines: list[str] = []
    cluster = SweepCluster(num_cpus=2, poll_s=0.5)
    results = sweep(configs, [0, 1], out, cluster=cluster, report=lines.append)
    watcher.join(timeout=1)
    assert killed, "the trial finished before it could be killed"
    assert sorted(results) == ["push_shrunk_a_s0", "push_shrunk_a_s1", "push_shrunk_b_s0",
                               "push_shrunk_b_s1"]  # fmt: skip
    for name in results:
        assert [int(r["epoch"]) for r in read_rows(out / name)] == [0, 1, 2, 3], name
    attempts = (victim / "attempts.log").read_text().splitlines()
    assert [a.split()[3] for a in attempts] == ["start", "resume"]
    # trials at the sweep's own priority, not Ray's default of 15 nicer
    assert {int(a.split()[5]) for a in attempts} == {os.nice(0)}
    assert any("epoch" in line and "success" in line for line in lines)  # progress while running


def test_action_path_is_checked_and_reaches_the_env(tmp_path: Path):
    """``action_path = "raw"`` trains on the paper's path (the IK solution straight to the
    motors); such a run is analyzed on that path and refused by ``package``."""
    from anthro_stack.analysis import analyze_run
    from anthro_stack.config import ConfigError
    from anthro_stack.export.package import package_run
    from anthro_stack.rl.config import DDPGConfig, LoopConfig, TrainConfig

    with pytest.raises(ConfigError, match="action_path='rwa'; valid: command_layer, raw"):
        TrainConfig(action_path="rwa")
    cfg = TrainConfig(
        action_path="raw",
        ddpg=DDPGConfig(hidden=16, layers=1, batch_size=8),
        loop=LoopConfig(epochs=0, eval_episodes=0),
    )
    assert cfg.env_kwargs()["raw"] is True
    assert TrainConfig().env_kwargs()["raw"] is False
    from anthro_stack.runs import train_run

    train_run(cfg, 0, tmp_path / "run", tmp_path, progress=False)
    assert '"action_path": "raw"' in (tmp_path / "run" / "config.json").read_text()
    assert len(analyze_run(tmp_path / "run", episodes=1)) == 1
    with pytest.raises(ValueError, match="action_path='raw'"):
        package_run(tmp_path / "run", tmp_path / "policy")
    assert not (tmp_path / "policy").exists()
