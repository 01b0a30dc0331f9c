"""Fault scenarios as data (``hil/scenarios/*.toml``)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from anthro_stack.config import ConfigError, check_ranges, load_dataclass, ranged
from anthro_stack.paths import data_dir
from anthro_stack.robot import DEFAULT_ROBOT, RobotSpec, load_robot


@dataclass(frozen=True)
class FaultScenario:
    """What the rig does to the bus, starting ``fault_at`` seconds after the stack starts.

    Attributes:
        description: one line for logs.
        fault_at: when the fault begins [s].
        drop_rate: probability that a reply is lost.
        latency, jitter: extra reply delay [s] and its uniform spread [s].
        stale_rate: probability that a motor repeats its previous reply instead of a fresh one.
        corrupt_rate: probability that a reply payload is garbled.
        silent_motor: this motor stops answering ("" = none).
        hot_motor: this motor reports a temperature above the fault threshold ("" = none).
        bus_off: the host's sends fail (bus-off) from ``fault_at`` on.
        lying_motor: this motor's replies report its position plus ``lying_offset`` [rad,
            joint units] - well-formed frames with a value that cannot be true ("" = none).
        lying_offset: that offset; small ones (inside the limits) show as a jump, large ones
            land outside the joint limits.
        foreign_commander: another node sends command frames to this motor ("" = none).
        pushed_motor: something external (a person, a collision) moves this joint at
            ``push_speed`` whatever its motor does - the guard's tracking reflex must catch it
            ("" = none; the rig's cheap plant only).
        push_speed: that speed [rad/s, joint units]; below the CAN target's jump check, so only
            the following error shows it.
        expected_status: the status the stack must reach: "FAULT_FEEDBACK" or "OK" (the
            fault is tolerable: the stack keeps running).
        detect_periods: the stack reaches its safe state within this many control periods
            after the fault becomes detectable (fault_at + the feedback timeout).
        robot: the robot whose motors the scenario names (a name in ``controllers/robots``).
    """

    description: str = ""
    robot: str = DEFAULT_ROBOT
    fault_at: float = ranged(0.3, 0.0, 60.0)
    drop_rate: float = ranged(0.0, 0.0, 1.0)
    latency: float = ranged(0.0, 0.0, 1.0)
    jitter: float = ranged(0.0, 0.0, 1.0)
    stale_rate: float = ranged(0.0, 0.0, 1.0)
    corrupt_rate: float = ranged(0.0, 0.0, 1.0)
    silent_motor: str = ""
    hot_motor: str = ""
    bus_off: bool = False
    lying_motor: str = ""
    lying_offset: float = ranged(0.0, -12.0, 12.0)
    foreign_commander: str = ""
    pushed_motor: str = ""
    push_speed: float = ranged(0.0, 0.0, 10.0)
    expected_status: str = "FAULT_FEEDBACK"
    detect_periods: int = ranged(3, 1, 1000)

    def __post_init__(self) -> None:
        check_ranges(self, "scenario")
        joints = load_robot(self.robot).commanded
        for name in MOTOR_FIELDS:
            v = getattr(self, name)
            if v and v not in joints:
                raise ConfigError(f"scenario.{name}={v!r}; valid: {', '.join(joints)}")
        if self.pushed_motor and self.push_speed <= 0:
            raise ConfigError("scenario.push_speed must be > 0 with a pushed_motor")
        if self.expected_status not in ("FAULT_FEEDBACK", "OK"):
            raise ConfigError("scenario.expected_status must be FAULT_FEEDBACK or OK")


#: the fields that name a motor (a commanded joint of the scenario's robot)
MOTOR_FIELDS = ("silent_motor", "hot_motor", "lying_motor", "foreign_commander", "pushed_motor")


def on_robot(scenario: FaultScenario, robot: RobotSpec) -> FaultScenario:
    """``scenario`` on another robot: each motor it names becomes ``robot``'s motor at the same
    place (the same arm joint counted from the base, or the gripper; the scenarios in
    ``hil/scenarios`` name the anthro_arm's). A place the robot does not have is refused."""
    ours = load_robot(scenario.robot)
    moved: dict[str, Any] = {}
    for name in MOTOR_FIELDS:
        motor = getattr(scenario, name)
        if not motor:
            continue
        i = ours.commanded.index(motor)
        if i == len(ours.arm_joints):  # the gripper
            moved[name] = robot.commanded[-1]
        elif i < len(robot.arm_joints):
            moved[name] = robot.arm_joints[i]
        else:
            raise ValueError(f"scenario.{name}={motor!r}: {robot.name} has no arm joint {i + 1}")
    return dataclasses.replace(scenario, robot=robot.name, **moved)


def scenario_paths() -> list[Path]:
    return sorted((data_dir("hil") / "scenarios").glob("*.toml"))


def load_scenario(path: Path) -> FaultScenario:
    return load_dataclass(FaultScenario, path)
