"""The CAN target: the Target interface over any python-can bus, MIT-mode motors.

Per :meth:`CanTarget.write` (one control tick) every motor gets one command frame; replies are
drained without blocking and kept per motor with the host time they arrived. The joint state is
assembled from the latest reply of each motor and stamped with the *oldest* of them, so one
silent motor ages the whole state and the guard's feedback timeout trips.

Faults (:meth:`faults`): a silent motor (a command of ours unanswered for longer than
``reply_timeout``: a motor answers commands, so a host that sent nothing for a while - its own
overrun - does not make the motors silent; its feedback still ages, and the guard's feedback
timeout judges that), a reply error code,
over-temperature, feedback at the end of the encoding range (saturated, hence unknown), a
reported position that moved faster than ``max_speed_factor`` x the joint's URDF velocity limit
since the previous position was first reported (it cannot be true; replies repeating old data
count, for at most ``reply_timeout``), command frames on a motor's command id
that this node did not send (another node drives the motor), a send failure or bus error.
Positions outside the joint limits are the guard's check (every target). Every call is
non-blocking or has a timeout; :meth:`faults` only reads.

The MIT firmware zeroes its command and goes limp when commands stop; the host therefore never
stops sending while enabled - the guard writes every tick, a "hold" included. Disabling sends
the disable frame to every motor; it happens on :meth:`close` and on leaving the context manager
(also on an exception). An e-stop is the guard's controlled stop and hold, not a disable.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import can
import numpy as np

from anthro_stack.control.dynamics import InverseDynamics
from anthro_stack.robot import joint_table
from anthro_stack.targets.base import Target, TargetError
from anthro_stack.targets.can import protocol as mit
from anthro_stack.targets.can.config import CanConfig
from anthro_stack.types import JointCommand, JointState


@dataclass
class MotorStatus:
    """Host-side view of one motor."""

    name: str
    position: float = float("nan")  # joint units
    velocity: float = float("nan")
    torque: float = float("nan")
    temperature: float = 0.0
    error: int = 0
    saturated: bool = False
    last_reply: float = -float("inf")  # host monotonic time [s]
    #: host time of the first reply that reported the current position, and how many replies
    #: have reported it since (a repeated reply may be old data: the motion it hides counts)
    position_since: float = -float("inf")
    position_replies: int = 0
    replies: int = 0
    clamped_commands: int = 0
    implausible: str = ""  # why a reply could not be true (latched)
    foreign_commands: int = 0  # command frames for this motor that another node sent


@dataclass
class CanCounters:
    sent: int = 0
    send_failures: int = 0
    received: int = 0
    undecodable: int = 0
    events: list[tuple[float, str]] = field(default_factory=list)


def open_bus(interface: str, channel: str, bitrate: float) -> can.BusABC:
    """A python-can bus from explicit settings only (config files and env vars ignored)."""
    if interface == "virtual":
        return can.Bus(interface=interface, channel=channel, ignore_config=True)
    return can.Bus(interface=interface, channel=channel, ignore_config=True, bitrate=int(bitrate))


class CanTarget(Target):
    """One MIT-mode motor per commanded joint of the robot (``config.robot``) on one bus.
    ``bus``: inject one (tests); ``clock``: the host time [s] (monotonic; tests inject one)."""

    def __init__(
        self,
        config: CanConfig,
        bus: can.BusABC | None = None,
        clock: Callable[[], float] = time.monotonic,
        owns_bus: bool | None = None,
    ) -> None:
        self.config = config
        self.clock = clock
        self.dt = 1.0 / config.bus.control_rate
        #: close the bus on :meth:`close` (default: only a bus this target opened)
        self.owns_bus = bus is None if owns_bus is None else owns_bus
        self.bus = (
            bus
            if bus is not None
            else open_bus(config.bus.interface, config.bus.channel, config.bus.bitrate)
        )
        self.motors = list(config.motors.values())
        self.status = [MotorStatus(n) for n in config.robot.commanded]
        self.by_master = {m.master_id: i for i, m in enumerate(self.motors)}
        self.by_command = {m.can_id: i for i, m in enumerate(self.motors)}
        robot = config.robot
        #: fastest believable joint speed per motor [rad/s, m/s] (joint units)
        self.max_speed = config.bus.max_speed_factor * joint_table(robot).max_velocity(
            robot.commanded
        )
        self.enabled = False
        self.counters = CanCounters()
        self._send_failed: str | None = None
        self.sent_at = [-float("inf")] * len(self.motors)
        #: host time of each motor's oldest command not answered yet (inf: all answered)
        self.unanswered_since = [float("inf")] * len(self.motors)
        #: command -> reply latencies [s] (bounded ring of the last 100 000)
        self.latencies: list[float] = []
        self.dynamics = InverseDynamics(robot) if config.bus.torque_feed_forward else None

    # --- bus I/O ------------------------------------------------------------------------
    def _send(self, can_id: int, data: bytes) -> None:
        try:
            self.bus.send(
                can.Message(arbitration_id=can_id, data=data, is_extended_id=False),
                timeout=self.dt / 4,
            )
            self.counters.sent += 1
            if self._send_failed is not None and self._send_failed.startswith("send failed"):
                self._send_failed = None  # the bus takes frames again
        except can.CanError as exc:
            self.counters.send_failures += 1
            self._send_failed = f"send failed: {exc}"
            raise TargetError(self._send_failed) from exc

    def poll(self) -> int:
        """Drain every waiting reply (non-blocking); returns how many were read."""
        n = 0
        while True:
            try:
                msg = self.bus.recv(timeout=0.0)
            except can.CanError as exc:
                self._send_failed = f"bus error: {exc}"
                return n
            if msg is None:
                if self._send_failed is not None and self._send_failed.startswith("bus error"):
                    self._send_failed = None  # reading works again
                return n
            n += 1
            self._handle(msg, self.clock())

    def _handle(self, msg: can.Message, stamp: float) -> None:
        i = self.by_master.get(msg.arbitration_id)
        if i is None and msg.arbitration_id in self.by_command:
            # our own sends are not received back: this frame came from another node
            self.status[self.by_command[msg.arbitration_id]].foreign_commands += 1
            return
        if i is None or len(msg.data) != 8:
            self.counters.undecodable += 1
            return
        motor, st = self.motors[i], self.status[i]
        rep = mit.decode_reply(bytes(msg.data), motor.ranges)
        if rep.motor_id != (motor.can_id & 0xF):
            self.counters.undecodable += 1
            return
        r = motor.ranges
        step = mit.quantization_step(-r.p_max, r.p_max, 16)
        st.saturated = abs(rep.p) >= r.p_max - step / 2
        position = rep.p / motor.transmission
        if position != st.position:
            if st.replies and not st.implausible:
                self._judge_move(i, position, stamp, step / motor.transmission)
            st.position_since, st.position_replies = stamp, 1
        elif self.unanswered_since[i] < float("inf"):
            st.position_replies += 1  # one per command answered: extra frames add no time
        st.position = position
        st.velocity = rep.v / motor.transmission
        st.torque = rep.t
        st.temperature = float(max(rep.t_mos, rep.t_rotor))
        st.error = rep.error
        st.last_reply = stamp
        st.replies += 1
        self.unanswered_since[i] = float("inf")  # a reply carries the motor's current state
        if self.sent_at[i] > -float("inf"):
            if len(self.latencies) >= 100_000:
                del self.latencies[:50_000]
            self.latencies.append(stamp - self.sent_at[i])
        self.counters.received += 1

    def _judge_move(self, i: int, position: float, stamp: float, step: float) -> None:
        """Latch ``implausible`` if motor ``i`` reached ``position`` faster than it can.

        The time allowed is at least one control period (replies drained together share a
        stamp) and, when the previous position was reported by several replies (a motor
        repeating old data), the time since it was first reported, one period per command
        those replies answered, for at most ``reply_timeout``: the window in which a motor
        may also stay silent. A position that changes after a long rest is thus judged over
        that window, not over the rest.
        """
        st = self.status[i]
        repeated = max(stamp - st.position_since, self.dt * st.position_replies)
        elapsed = max(stamp - st.last_reply, min(repeated, self.config.bus.reply_timeout), self.dt)
        moved = abs(position - st.position)
        allowed = self.max_speed[i] * elapsed + 2 * step
        if moved > allowed:
            st.implausible = (
                f"{st.name} position jumped {moved:.4f} in {elapsed * 1e3:.1f} ms "
                f"(> {allowed:.4f}: bus.max_speed_factor x its velocity limit)"
            )

    # --- Target interface ---------------------------------------------------------------
    def enable(self) -> None:
        """Send ENABLE to every motor; all must answer within ``enable_timeout``."""
        before = [s.replies for s in self.status]
        for m in self.motors:
            self._send(m.can_id, mit.ENABLE)
        deadline = self.clock() + self.config.bus.enable_timeout
        while self.clock() < deadline:
            self.poll()
            if all(s.replies > b for s, b in zip(self.status, before, strict=True)):
                self.enabled = True
                self.counters.events.append((self.now(), "enabled"))
                return
            time.sleep(0.0005)
        silent = [s.name for s, b in zip(self.status, before, strict=True) if s.replies == b]
        self.disable()
        raise TargetError(
            f"enable failed: no answer from {', '.join(silent)} within "
            f"{self.config.bus.enable_timeout} s"
        )

    def disable(self) -> None:
        for m in self.motors:
            try:
                self._send(m.can_id, mit.DISABLE)
            except TargetError:
                pass  # disabling is best effort; the firmware goes limp without commands anyway
        if self.enabled:
            self.counters.events.append((self.now(), "disabled"))
        self.enabled = False

    def read_state(self) -> JointState:
        self.poll()
        q = np.array([s.position for s in self.status])
        v = np.array([s.velocity for s in self.status])
        return JointState(q, v, min(s.last_reply for s in self.status))

    def write(self, command: JointCommand) -> None:
        if not self.enabled:
            raise TargetError("CanTarget.write while disabled")
        self.poll()
        tau = (
            np.zeros(len(self.motors))
            if self.dynamics is None
            else self.dynamics.torque(command.position, command.velocity, command.acceleration)
        )
        for j, m in enumerate(self.motors):
            cmd = mit.Command(
                p=float(command.position[j]) * m.transmission,
                v=float(command.velocity[j]) * m.transmission,
                kp=m.kp,
                kd=m.kd,
                t=float(tau[j]) / m.transmission,  # joint torque -> motor torque
            )
            data, clamped = mit.encode_command(cmd, m.ranges)
            if clamped:
                self.status[j].clamped_commands += 1
            self.sent_at[j] = sent = self.clock()
            if self.unanswered_since[j] == float("inf"):
                self.unanswered_since[j] = sent
            self._send(m.can_id, data)

    def now(self) -> float:
        return self.clock()

    def faults(self) -> tuple[str, ...]:
        out = []
        now = self.now()
        cfg = self.config.bus
        for s, since in zip(self.status, self.unanswered_since, strict=True):
            if now - since > cfg.reply_timeout:
                out.append(f"{s.name} silent for {now - since:.3f} s (no reply to a command)")
            if s.error:
                out.append(f"{s.name} reports error {s.error:#x}")
            if s.temperature > cfg.max_temperature:
                out.append(f"{s.name} over temperature ({s.temperature:.0f} C)")
            if s.saturated:
                out.append(f"{s.name} feedback out of range")
            if s.implausible:
                out.append(f"implausible feedback: {s.implausible}")
            if s.foreign_commands:
                out.append(
                    f"{s.name} commanded by another node ({s.foreign_commands} foreign frames)"
                )
        if self._send_failed:
            out.append(self._send_failed)
        return tuple(out)

    def close(self) -> None:
        try:
            self.disable()
        finally:
            if self.owns_bus:
                self.bus.shutdown()
