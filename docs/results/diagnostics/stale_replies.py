"""The HIL stale-replies scenario at a chosen rate of repeated replies, N runs per robot over
its own motor map: how many reach a feedback fault (the scenario expects none).
Usage: python stale_replies.py RATE N [ROBOT ...]   (default robots: panda anthro_arm)"""

import dataclasses
import sys
from pathlib import Path

from anthro_stack.config import load_controller_config
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.hil.runner import run_scenario
from anthro_stack.hil.scenario import load_scenario, on_robot
from anthro_stack.targets.can.config import load_can_config
from anthro_stack.types import Status

rate, n = float(sys.argv[1]), int(sys.argv[2])
scenario = load_scenario(Path(__file__).parents[3] / "hil/scenarios/stale_replies.toml")
for robot in sys.argv[3:] or ("panda", "anthro_arm"):
    ctrl = load_controller_config(robot=robot)
    kin = ArmKinematics(robot=ctrl.robot)
    faults = []
    for k in range(n):
        can = load_can_config(robot=robot)
        can = dataclasses.replace(can, bus=dataclasses.replace(can.bus, channel=f"stale_{robot}_{k}"))
        sc = dataclasses.replace(on_robot(scenario, ctrl.robot), stale_rate=rate)
        log = run_scenario(ctrl, can, sc, duration=0.7, kin=kin)
        if any(s >= Status.FAULT_FEEDBACK for s in log.status):
            faults.append(log.fault)
    print(f"{robot}: stale_rate {rate}: {len(faults)}/{n} runs faulted")
    for f in faults[:3]:
        print("   ", f)
