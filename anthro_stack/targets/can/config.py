"""CAN target configuration as frozen dataclasses: the bus (``controllers/can.toml``) and the
robot's motor map (its robot file's ``[motors.<joint>]`` tables)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from anthro_stack.config import ConfigError, check_range, check_ranges, from_dict, load_toml, ranged
from anthro_stack.paths import controller_config_path
from anthro_stack.robot import (
    CAN_TABLES,
    DEFAULT_ROBOT,
    RobotSpec,
    load_robot,
    robot_file,
    robot_tables,
)
from anthro_stack.targets.can import protocol as mit
from anthro_stack.targets.can.protocol import MotorRanges, bus_load


@dataclass(frozen=True)
class BusConfig:
    """The bus and loop timing.

    Attributes:
        interface, channel: python-can backend and channel, given explicitly.
        bitrate: bus bit rate [bit/s]. max_load: refused above this fraction.
        control_rate: command rate per motor [Hz].
        reply_timeout: how long a command may stay unanswered before its motor is silent [s].
        enable_timeout: time every motor has to answer the enable frame [s].
        max_temperature: MOS/rotor temperature fault threshold [degC].
        max_speed_factor: a reported position that moved faster than this times the joint's
            URDF velocity limit since the motor's previous reply cannot be true (a fault)
            [1]; the elapsed time is at least one control period (replies can arrive bunched)
            and covers replies that repeated the previous position, up to ``reply_timeout``.
        check_load: refuse rates above ``max_load``; false only to benchmark the host loop on
            the virtual bus beyond what one real bus carries.
        torque_feed_forward: send the URDF model's inverse dynamics of each command (gravity
            and the commanded acceleration, :mod:`anthro_stack.control.dynamics`) as the MIT
            feed-forward torque, so the motors' PD terms only correct errors; false sends 0.
    """

    interface: str = "virtual"
    channel: str = "anthro_hil"
    bitrate: float = ranged(1_000_000.0, 10_000.0, 1_000_000.0)
    max_load: float = ranged(0.8, 0.0, 1.0, lo_open=True)
    control_rate: float = ranged(250.0, 1.0, 2000.0)
    reply_timeout: float = ranged(0.02, 0.0005, 1.0)
    enable_timeout: float = ranged(0.2, 0.001, 10.0)
    max_temperature: float = ranged(80.0, 20.0, 200.0)
    max_speed_factor: float = ranged(2.0, 1.0, 100.0)
    check_load: bool = True
    torque_feed_forward: bool = True

    def __post_init__(self) -> None:
        check_ranges(self, "bus")


@dataclass(frozen=True)
class MotorConfig:
    """One motor: ids, MIT ranges, PD gains and the joint-to-motor transmission."""

    can_id: int = ranged(1, 1, 0x7FF)
    master_id: int = ranged(17, 0, 0x7FF)
    p_max: float = 12.5
    v_max: float = 30.0
    kp_max: float = 500.0
    kd_max: float = 5.0
    t_max: float = 10.0
    kp: float = 30.0
    kd: float = 1.0
    transmission: float = ranged(1.0, 1e-3, 1e4)

    def __post_init__(self) -> None:
        check_ranges(self, "motor")
        check_range("motor.kp", self.kp, 0.0, self.kp_max)
        check_range("motor.kd", self.kd, 0.0, self.kd_max)

    @cached_property
    def ranges(self) -> MotorRanges:
        """The firmware's MIT ranges (built once per motor, not per frame)."""
        return MotorRanges(self.p_max, self.v_max, self.kp_max, self.kd_max, self.t_max)

    def joint_space(self) -> JointSpaceMotor:
        """This motor seen from its joint (the transmission folded in): gains, torque limit,
        and the resolution of the reply's position and velocity fields."""
        n = self.transmission
        return JointSpaceMotor(
            joint_per_motor=1.0 / n,
            kp=self.kp * n * n,
            kd=self.kd * n * n,
            max_torque=self.t_max * n,
            position_step=mit.quantization_step(-self.p_max, self.p_max, mit.POSITION_BITS) / n,
            position_origin=-self.p_max / n,
            velocity_step=mit.quantization_step(-self.v_max, self.v_max, mit.VELOCITY_BITS) / n,
            velocity_origin=-self.v_max / n,
        )


@dataclass(frozen=True)
class JointSpaceMotor:
    """A motor in joint units (rad or m): MIT gains kp [N m/rad] and kd [N m s/rad] (N/m, N s/m
    for the hand), torque limit [N m] (N), and the protocol's grid of measured values: every
    reported position is ``position_origin + k * position_step`` (likewise velocity);
    ``joint_per_motor``: joint units per motor radian (1 / transmission)."""

    joint_per_motor: float
    kp: float
    kd: float
    max_torque: float
    position_step: float
    position_origin: float
    velocity_step: float
    velocity_origin: float


@dataclass(frozen=True)
class CanConfig:
    """The bus and one motor per commanded joint of ``robot``, in its order."""

    robot: RobotSpec
    bus: BusConfig = field(default_factory=BusConfig)
    motors: dict[str, MotorConfig] = field(default_factory=dict)

    def __post_init__(self) -> None:
        joints = self.robot.commanded
        if tuple(self.motors) != joints:
            raise ConfigError(
                f"motors must be, in order: {', '.join(joints)}; got {', '.join(self.motors)}"
            )
        ids = [m.can_id for m in self.motors.values()] + [m.master_id for m in self.motors.values()]
        if len(set(ids)) != len(ids):
            raise ConfigError("motor can_id and master_id values must all be distinct")
        load = bus_load(len(self.motors), self.bus.control_rate, self.bus.bitrate)
        if load > self.bus.max_load and self.bus.check_load:
            best = self.bus.max_load / load * self.bus.control_rate
            raise ConfigError(
                f"bus.control_rate={self.bus.control_rate} Hz needs {100 * load:.0f} % of the "
                f"{self.bus.bitrate / 1e6:g} Mbit/s bus for {len(self.motors)} motors (command + "
                f"reply, worst-case stuffing); limit {100 * self.bus.max_load:.0f} %: at most "
                f"{best:.0f} Hz"
            )


def load_can_config(path: Path | None = None, robot: str = DEFAULT_ROBOT) -> CanConfig:
    """The bus of ``controllers/can.toml`` (or ``path``) and the motors of ``robot``'s file;
    every error is one line naming the files and the key."""
    path = controller_config_path("can") if path is None else path
    motors_path = robot_file(robot)
    data = load_toml(path)
    if "motors" in data:
        raise ConfigError(f"{path}: motors belong in the robot file ({motors_path})")
    try:
        tables = robot_tables(motors_path, CAN_TABLES)
        return from_dict(CanConfig, {**data, **tables, "robot": load_robot(robot)})
    except ConfigError as exc:
        raise ConfigError(f"{path} + {motors_path}: {exc}") from exc
