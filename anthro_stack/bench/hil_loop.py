"""HIL loop: the command layer driving 8 mock MIT motors over python-can's virtual bus.

Runs the real loop (CommandLayer -> guard -> CanTarget -> virtual bus -> mock rig thread ->
replies) at the given rate for a few seconds and reports the tick period (p50/p99), deadline
misses (a tick starting more than one period late) and the command -> reply latency
(p50/p99). It also prints the bus budget of that rate on a real classic-CAN bus.

Run: ``anthro-stack bench hil-loop [--rate 500]``.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from anthro_stack.config import RatesConfig, load_controller_config
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.hil.runner import run_scenario
from anthro_stack.hil.scenario import FaultScenario
from anthro_stack.targets.can import protocol as mit
from anthro_stack.targets.can.config import CanConfig, load_can_config


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="anthro-stack bench hil-loop",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--rate", type=float, default=500.0, help="control rate [Hz]")
    parser.add_argument("--seconds", type=float, default=5.0)
    args = parser.parse_args(argv)
    can_cfg = load_can_config()
    bus = dataclasses.replace(
        can_cfg.bus, control_rate=args.rate, check_load=False, channel="bench_hil"
    )
    cfg = CanConfig(robot=can_cfg.robot, bus=bus, motors=can_cfg.motors)
    ctrl = load_controller_config()
    # policy at 12.5 Hz keeps an integer number of ticks per action at 500 Hz
    policy = args.rate / round(args.rate / 12.0)
    ctrl = dataclasses.replace(
        ctrl, rates=RatesConfig(physics=ctrl.rates.physics, control=args.rate, policy=policy)
    )
    log = run_scenario(
        ctrl,
        cfg,
        FaultScenario(expected_status="OK"),
        duration=args.seconds,
        kin=ArmKinematics(robot=ctrl.robot),
    )
    target_latencies = log.latencies
    dt = 1.0 / args.rate
    periods = np.array(log.period_s[1:])
    late = int(np.sum(periods > 2 * dt))
    lat = np.array(target_latencies) * 1e6
    load = mit.bus_load(8, args.rate, 1e6)
    print(
        f"HIL loop: 8 motors at {args.rate:.0f} Hz for {args.seconds:.0f} s "
        f"({len(log.t)} ticks), policy {policy:.1f} Hz"
    )
    print(
        f"tick period: p50 {1e3 * np.median(periods):.3f} ms, p99 "
        f"{1e3 * np.percentile(periods, 99):.3f} ms (nominal {1e3 * dt:.3f} ms)"
    )
    print(
        f"deadline misses (a period over 2x nominal): {late} of {len(periods)} "
        f"= {100 * late / max(len(periods), 1):.2f} % (target <= 0.1 %)"
    )
    print(
        f"tick compute (layer + CAN I/O): p50 {1e6 * np.median(log.tick_s):.0f} us, p99 "
        f"{1e6 * np.percentile(log.tick_s, 99):.0f} us"
    )
    print(
        f"command -> reply latency: p50 {np.median(lat):.0f} us, p99 "
        f"{np.percentile(lat, 99):.0f} us ({len(lat)} replies)"
    )
    print(f"statuses: {sorted({s.name for s in log.status})}")
    print(
        f"bus budget on a real 1 Mbit/s classic CAN bus: {100 * load:.0f} % (worst-case "
        f"stuffing); the 80 % limit allows {0.8 / mit.bus_load(8, 1.0, 1e6):.0f} Hz for "
        "8 motors with command + reply"
    )
    return 0
