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
                "--gif",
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
        "push",
        "expert",
        1,
        1000,
        max_steps=24,
        capture=deploy.Capture(progress=False),
        channel="test_deploy_can",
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

    result = deploy.run("push", "expert", 1, 4_000_000, capture=deploy.Capture(progress=False))
    m = result.summary()
    assert m["success_rate"] == 1.0
    # sparse -1/0 reward: the return counts the steps the cube was off the goal
    assert -150 <= m["mean_return"] <= -m["mean_steps_to_success"] + 1
    assert m["rms_acceleration"] > 0 and 0 <= m["at_limit_fraction"] <= 1


def test_the_expert_and_an_exported_policy_are_both_policies():
    from anthro_stack.deploy import make_policy
    from anthro_stack.envs.layout import observation_size
    from anthro_stack.paths import data_dir

    for task in ("push", "pick_and_place"):
        for name in ("expert", str(data_dir("policies") / task)):
            p = make_policy(task, name)
            assert p.action_mode in ("scale", "clip") and 0 < p.clip_limit <= 1
            p.reset()
            n = observation_size(task, p.command_state)
            obs = {"observation": np.zeros(n), "achieved_goal": np.zeros(3),
                   "desired_goal": np.array([0.3, 0.0, 0.1])}  # fmt: skip
            assert p.act_obs(obs).shape == (4,)


def test_tick_clock_paces_and_does_not_burst_after_a_late_tick():
    import time

    from anthro_stack.runtime import TickClock

    clock = TickClock(0.002)
    t0 = clock.wait()
    time.sleep(0.02)  # ten periods late
    late = clock.wait()  # at once
    after = [clock.wait() for _ in range(3)]
    assert late - t0 >= 0.02
    # no burst of catch-up ticks: the next ones keep (about) one period apart
    gaps = np.diff([late, *after])
    assert gaps.min() >= 0.002 * 0.5
    # the overrun is counted (a loaded machine may add late ticks of its own)
    assert clock.late_ticks >= 1
    assert clock.max_lateness >= 0.02 - 0.002


def test_real_time_loop_starts_acts_every_action_and_ticks_in_order():
    import gc
    import sys

    from anthro_stack.runtime import RealTimeLoop

    calls: list[str] = []

    class Layer:
        def start(self) -> None:
            calls.append("start")

        def tick(self) -> str:
            calls.append("tick")
            # inside the real-time section: the collector off, a short switch interval
            assert not gc.isenabled() and sys.getswitchinterval() < 1e-3
            return "OK"

    switch, enabled = sys.getswitchinterval(), gc.isenabled()
    times: list[float] = []
    loop = RealTimeLoop(Layer(), 0.001, 3)
    clock = loop.run(
        7,
        lambda: calls.append("act"),
        period=lambda: 0.002,  # the hook's period paces the ticks, not dt
        before_tick=lambda t: calls.append("before"),
        after_tick=lambda t, status: times.append(t) or calls.append(f"after {status}"),
    )
    tick = ["before", "tick", "after OK"]
    assert calls == ["start", "act", *tick * 3, "act", *tick * 3, "act", *tick]
    # never early (a loaded machine makes ticks late, not early): the 7th tick is 6 periods on
    assert times[-1] >= 6 * 0.002 - 1e-6 and np.all(np.diff(times) > 0)
    assert clock is loop.clock
    assert (sys.getswitchinterval(), gc.isenabled()) == (switch, enabled)
    with pytest.raises(ValueError, match="ticks_per_action >= 1"):
        RealTimeLoop(Layer(), 0.001, 0)


def test_a_nested_real_time_section_leaves_the_outer_one_in_force():
    import gc
    import sys

    from anthro_stack.runtime import realtime

    switch, enabled = sys.getswitchinterval(), gc.isenabled()
    with realtime():
        inside = (sys.getswitchinterval(), gc.isenabled())
        with realtime():  # a RealTimeLoop.run inside a caller's section (a rig started first)
            pass
        assert (sys.getswitchinterval(), gc.isenabled()) == inside
        assert inside[1] is False and inside[0] < switch
    assert (sys.getswitchinterval(), gc.isenabled()) == (switch, enabled)


def test_a_policy_or_bus_at_other_rates_is_refused_in_one_line():
    """A policy's actions are motions per policy period: one trained at another policy or
    control rate, or a bus at another control rate than the controller's, is refused."""
    from types import SimpleNamespace

    from anthro_stack.config import RatesConfig
    from anthro_stack.deploy import check_rates

    rates = RatesConfig()
    same = {"policy_hz": rates.policy, "control_hz": rates.control}
    check_rates(SimpleNamespace(meta={"rates": same}), rates, rates.control)  # type: ignore[arg-type]
    for key in same:
        other = SimpleNamespace(meta={"rates": {**same, key: same[key] * 2}})
        with pytest.raises(ValueError, match=f"rates.{key[:-3]}") as info:
            check_rates(other, rates)  # type: ignore[arg-type]
        assert "\n" not in str(info.value)
    with pytest.raises(ValueError, match=r"bus\.control_rate = 500\.0 Hz"):
        check_rates(SimpleNamespace(), rates, 500.0)  # type: ignore[arg-type]
