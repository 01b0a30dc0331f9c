"""Run the command layer against the mock rig at the control rate, with a fault scenario.

The loop is paced by the wall clock (``time.perf_counter`` and a short sleep), like a robot's
control loop; every tick is logged (time, status, the written command), so a test or bench can
check timing, limits and the reaction to the fault afterwards.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from anthro_stack.command import CommandLayer, start_pose
from anthro_stack.config import ControllerConfig
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.hil.rig import BusOffWrapper, MockRig
from anthro_stack.hil.scenario import FaultScenario
from anthro_stack.runtime import RealTimeLoop, realtime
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


def run_scenario(
    ctrl: ControllerConfig,
    can_cfg: CanConfig,
    scenario: FaultScenario,
    duration: float = 0.8,
    kin: ArmKinematics | None = None,
    seed: int = 0,
    action: np.ndarray | None = None,
) -> RunLog:
    """Start the rig, run the layer for ``duration`` s with a small constant action in the
    host's real-time loop (:class:`~anthro_stack.runtime.RealTimeLoop`), stop."""
    if scenario.robot != can_cfg.robot.name:
        raise ValueError(
            f"scenario names {scenario.robot}'s motors, the rig has {can_cfg.robot.name}'s "
            "(hil.scenario.on_robot moves them)"
        )
    q0 = start_pose(ctrl, hand_closed=False)
    log = RunLog(dt=1.0 / can_cfg.bus.control_rate)
    action = np.array([0.01, 0.0, -0.005, 0.0]) if action is None else action
    # the real-time section from before the rig starts (its scenario's clock runs from then)
    with realtime(), MockRig(can_cfg, q0, scenario, seed=seed) as rig:
        host_bus = BusOffWrapper(
            open_bus(can_cfg.bus.interface, can_cfg.bus.channel, can_cfg.bus.bitrate)
        )
        target = CanTarget(can_cfg, bus=host_bus, owns_bus=True)
        with target:
            layer = CommandLayer(target, ctrl, kin=kin, clip_limit=0.05, action_mode="clip")
            loop = RealTimeLoop(layer, log.dt, ctrl.rates.ticks_per_action)
            last = [0.0, 0.0]  # the last tick's time [s] and its start [s, perf_counter]

            def before_tick(t: float) -> None:
                log.period_s.append(t - last[0])
                last[0], last[1] = t, time.perf_counter()
                if scenario.bus_off and t >= scenario.fault_at:
                    host_bus.failing = True

            def after_tick(t: float, status: Status) -> None:
                log.tick_s.append(time.perf_counter() - last[1])
                log.t.append(t)
                log.status.append(status)
                log.q.append(layer.written.position.copy())

            log.start = time.monotonic()
            loop.run(
                round(duration / log.dt),
                lambda: layer.act(action),
                before_tick=before_tick,
                after_tick=after_tick,
            )
            log.fault = layer.guard.fault
            log.events = list(layer.guard.counters.events) + list(target.counters.events)
            log.latencies = list(target.latencies)
        del rig
    return log
