"""Run the command layer against the mock rig at the control rate, with a fault scenario.

The loop is paced by the wall clock (``time.perf_counter`` and a short sleep), like a robot's
control loop; every tick is logged (time, status, the written command), so a test or bench can
check timing, limits and the reaction to the fault afterwards.
"""

from __future__ import annotations

import contextlib
import gc
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from anthro_stack.command import CommandLayer, start_pose
from anthro_stack.config import ControllerConfig
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.hil.rig import BusOffWrapper, MockRig
from anthro_stack.hil.scenario import FaultScenario
from anthro_stack.runtime import TickClock
from anthro_stack.targets.can.config import CanConfig
from anthro_stack.targets.can.target import CanTarget, open_bus
from anthro_stack.types import Status


@dataclass
class RunLog:
    t: list[float] = field(default_factory=list)
    status: list[Status] = field(default_factory=list)
    q: list[np.ndarray] = field(default_factory=list)
    tick_s: list[float] = field(default_factory=list)
    period_s: list[float] = field(default_factory=list)
    fault: str | None = None
    start: float = 0.0
    dt: float = 0.0
    events: list[tuple[float, str]] = field(default_factory=list)
    latencies: list[float] = field(default_factory=list)  # command -> reply [s]

    def first(self, status: Status) -> float | None:
        for t, s in zip(self.t, self.status, strict=True):
            if s is status:
                return t
        return None


@contextlib.contextmanager
def realtime() -> Iterator[None]:
    """A real-time section for a host loop that shares its process with a mock rig thread:
    the interpreter's thread switch interval drops from 5 ms to 0.1 ms (else a rig thread
    holding the GIL delays a control tick by a whole slice; a real rig is another machine) and
    the garbage collector is off (collected and frozen before; a full collection can take
    milliseconds)."""
    previous = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    gc.collect()
    gc.freeze()
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()
        gc.unfreeze()
        sys.setswitchinterval(previous)


def run_scenario(
    ctrl: ControllerConfig,
    can_cfg: CanConfig,
    scenario: FaultScenario,
    duration: float = 0.8,
    kin: ArmKinematics | None = None,
    seed: int = 0,
    action: np.ndarray | None = None,
) -> RunLog:
    """Start the rig, run the layer for ``duration`` s with a small constant action, stop
    (inside :func:`realtime`)."""
    with realtime():
        return _run(ctrl, can_cfg, scenario, duration, kin, seed, action)


def _run(
    ctrl: ControllerConfig,
    can_cfg: CanConfig,
    scenario: FaultScenario,
    duration: float,
    kin: ArmKinematics | None,
    seed: int,
    action: np.ndarray | None,
) -> RunLog:
    q0 = start_pose(ctrl, hand_closed=False)
    log = RunLog(dt=1.0 / can_cfg.bus.control_rate)
    action = np.array([0.01, 0.0, -0.005, 0.0]) if action is None else action
    with MockRig(can_cfg, q0, scenario, seed=seed) as rig:
        host_bus = BusOffWrapper(
            open_bus(can_cfg.bus.interface, can_cfg.bus.channel, can_cfg.bus.bitrate)
        )
        target = CanTarget(can_cfg, bus=host_bus)
        target.owns_bus = True
        with target:
            layer = CommandLayer(target, ctrl, kin=kin, clip_limit=0.05)
            layer.start()
            log.start = time.monotonic()
            ticks_per_action = ctrl.rates.ticks_per_action
            clock = TickClock(log.dt)
            k = 0
            last = clock.next_tick
            while time.monotonic() - log.start < duration:
                now = clock.wait()
                log.period_s.append(now - last)
                last = now
                t_rel = time.monotonic() - log.start
                if scenario.bus_off and t_rel >= scenario.fault_at:
                    host_bus.failing = True
                if k % ticks_per_action == 0:
                    layer.act(action)
                s = layer.tick()
                log.tick_s.append(time.perf_counter() - now)
                log.t.append(t_rel)
                log.status.append(s)
                log.q.append(layer.written.position.copy())
                k += 1
            log.fault = layer.guard.fault
            log.events = list(layer.guard.counters.events) + list(target.counters.events)
            log.latencies = list(target.latencies)
        del rig
    return log
