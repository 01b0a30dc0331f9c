"""HIL: the whole stack against mock MIT motors on python-can's virtual bus, with faults."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from anthro_stack.command import stream_limits
from anthro_stack.config import load_controller_config
from anthro_stack.hil.runner import run_scenario
from anthro_stack.hil.scenario import load_scenario, scenario_paths
from anthro_stack.targets.can.config import load_can_config
from anthro_stack.types import Status

CTRL = load_controller_config()
CAN = load_can_config()


def unique_channel(name: str):  # type: ignore[no-untyped-def]
    """A channel of its own per test, so rigs of different tests never meet."""
    bus = dataclasses.replace(CAN.bus, channel=f"hil_{name}")
    return dataclasses.replace(CAN, bus=bus)


@pytest.mark.hil
@pytest.mark.parametrize("path", scenario_paths(), ids=lambda p: p.stem)
def test_scenario_reaches_safe_state(path, kin):
    sc = load_scenario(path)
    log = run_scenario(CTRL, unique_channel(path.stem), sc, duration=0.7, kin=kin)
    assert len(log.t) > 100
    Q = np.array(log.q)
    lim = stream_limits(CTRL)
    dt = log.dt
    assert np.all(Q >= lim.lower) and np.all(Q <= lim.upper)
    V = np.diff(Q, axis=0) / dt
    A = np.diff(V, axis=0) / dt
    assert np.all(np.abs(V) <= lim.max_velocity * (1 + 1e-5))
    assert np.all(np.abs(A) <= lim.max_acceleration * (1 + 1e-5))
    if sc.expected_status == "OK":
        faults = [s for s in log.status if s >= Status.FAULT_FEEDBACK]
        assert not faults, (log.fault, log.events)
        return
    t_fault = log.first(Status.FAULT_FEEDBACK)
    assert t_fault is not None, log.events
    immediate = sc.bus_off or sc.hot_motor or sc.lying_motor or sc.foreign_commander
    detectable = sc.fault_at + (0.0 if immediate else CAN.bus.reply_timeout)
    if sc.latency:
        detectable = sc.fault_at + CAN.bus.reply_timeout
    delay_periods = (t_fault - detectable) / dt
    assert delay_periods <= sc.detect_periods, (t_fault, detectable, log.events)
    assert log.fault  # reported
    # after the fault: stopped and held (the stream comes to rest)
    after = Q[int(len(Q) * 0.9) :]
    assert np.abs(np.diff(after, axis=0)).max() / dt < 0.05
    assert any("fault" in e for _, e in log.events)  # logged


@pytest.mark.hil
def test_enable_fails_cleanly_without_motors(kin):
    from anthro_stack.targets.base import TargetError
    from anthro_stack.targets.can.target import CanTarget

    with (
        CanTarget(unique_channel("empty")) as target,
        pytest.raises(TargetError, match="no answer"),
    ):
        target.enable()
