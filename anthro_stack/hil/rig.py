"""Mock MIT motors on a python-can bus, behaving like the firmware, with fault injection.

Each :class:`MockMotor` answers every command with its state, quantized by the same frame
format; it does not answer while disabled, goes limp (zero command) when commands stop for
longer than ``command_timeout``, and heats with the square of its torque. The motors' dynamics
come from a :class:`MotorPlant` - a cheap per-joint model (inertia, viscous damping, the MIT PD
law, torque limit, the arm's weight as the URDF's gravity torque) integrated in real time at
2 kHz - or from a PyBullet plant: the arm of a
:class:`~anthro_stack.sim.Scene` (with the cube, so a whole task runs over CAN) stepped at its
physics rate in real time, each motor tracking its MIT command with PyBullet's (implicit,
stable) position motor limited to the motor's torque. The rig runs in its own thread on its own
bus object, like a separate device; :class:`FaultScenario` decides what it drops, delays,
repeats, garbles or silences.
"""

from __future__ import annotations

import heapq
import threading
import time
from dataclasses import dataclass

import can
import numpy as np

from anthro_stack.control.dynamics import InverseDynamics
from anthro_stack.hil.scenario import FaultScenario
from anthro_stack.sim.motors import MitMotors
from anthro_stack.sim.scene import Scene
from anthro_stack.targets.can import protocol as mit
from anthro_stack.targets.can.config import CanConfig
from anthro_stack.targets.can.target import open_bus
from anthro_stack.targets.pybullet import Actuation


@dataclass
class MotorPlant:
    """Motor-side state of one joint: position p [rad], velocity v [rad/s], temperature [C].

    Attributes:
        inertia: reflected inertia [kg m^2]. damping: viscous [N m s/rad].
        heat: temperature rise per N^2 m^2 s [C]. cooling: relaxation rate [1/s].
    """

    p: float = 0.0
    v: float = 0.0
    inertia: float = 0.02
    damping: float = 0.3
    temperature: float = 30.0
    heat: float = 0.05
    cooling: float = 0.05
    ambient: float = 30.0

    def advance(self, torque: float, dt: float) -> None:
        a = (torque - self.damping * self.v) / self.inertia
        self.v += a * dt
        self.p += self.v * dt
        self.temperature += (
            self.heat * torque * torque - self.cooling * (self.temperature - self.ambient)
        ) * dt


class MockMotor:
    """Firmware behaviour of one MIT-mode motor."""

    def __init__(
        self,
        can_id: int,
        master_id: int,
        ranges: mit.MotorRanges,
        p0: float,
        command_timeout: float = 0.1,
    ) -> None:
        self.can_id, self.master_id, self.ranges = can_id, master_id, ranges
        self.plant = MotorPlant(p=p0)
        self.enabled = False
        #: the joint rests on its holding brake until the motor is first enabled (the stack
        #: takes tens of ms from the rig's start to its enable frames; gravity would otherwise
        #: drop the arm meanwhile)
        self.braked = True
        self.command = mit.Command(0.0, 0.0, 0.0, 0.0, 0.0)
        self.last_command = -np.inf
        self.command_timeout = command_timeout
        self.torque = 0.0
        self.last_reply: bytes | None = None

    def torque_now(self, now: float) -> float:
        c = self.command
        if not self.enabled or now - self.last_command > self.command_timeout:
            return 0.0  # limp: the firmware zeroes its command when commands stop
        t = c.kp * (c.p - self.plant.p) + c.kd * (c.v - self.plant.v) + c.t
        return float(np.clip(t, -self.ranges.t_max, self.ranges.t_max))

    def reply(self, hot: bool = False, offset: float = 0.0, velocity_offset: float = 0.0) -> bytes:
        temp = 120 if hot else int(min(self.plant.temperature, 255))
        data, _ = mit.encode_reply(
            mit.Reply(
                self.can_id & 0xF,
                self.plant.p + offset,
                self.plant.v + velocity_offset,
                self.torque,
                t_mos=temp,
                t_rotor=temp,
            ),
            self.ranges,
        )
        return data


class MockRig(threading.Thread):
    """The mock motors of a :class:`CanConfig` on the same bus channel, in a thread.

    ``actuation`` (with the PyBullet plant) makes the rig a less ideal arm, the same
    :class:`~anthro_stack.targets.pybullet.Actuation` the simulated target takes: commands act
    ``latency_ticks`` control periods after they arrive, the encoders are noisy (and quantized
    beyond the protocol's grid), the motors run the MIT law on the joints
    (:class:`~anthro_stack.sim.motors.MitMotors`, with ``kp``/``kd`` as the motors' effective
    gains and the frame's torque as feed-forward, and the joints' friction). Tick jitter is
    the host's (its loop), not the rig's.
    """

    def __init__(
        self,
        config: CanConfig,
        q0: np.ndarray,
        scenario: FaultScenario | None = None,
        seed: int = 0,
        plant_rate: float = 2000.0,
        scene: Scene | None = None,
        actuation: Actuation | None = None,
    ) -> None:
        super().__init__(daemon=True, name="mock-rig")
        self.bus = open_bus(config.bus.interface, config.bus.channel, config.bus.bitrate)
        self.motors = {
            m.can_id: MockMotor(m.can_id, m.master_id, m.ranges, float(q0[i]) * m.transmission)
            for i, m in enumerate(config.motors.values())
        }
        self.names = {m.can_id: n for n, m in config.motors.items()}
        self.scenario = scenario or FaultScenario(expected_status="OK")
        self.rng = np.random.default_rng(seed)
        self.scene = scene
        self.transmissions = [m.transmission for m in config.motors.values()]
        self.transmission_by_id = {m.can_id: m.transmission for m in config.motors.values()}
        self.dt = scene.config.time_step if scene is not None else 1.0 / plant_rate
        self.stop_event = threading.Event()
        self.start_time = time.monotonic()
        self.pending: list[tuple[float, int, bytes]] = []
        self.seq = 0
        self.frames_in = 0
        self.replies_out = 0
        self.lock = threading.Lock()
        self.dynamics = InverseDynamics(config.robot)
        self.actuation = actuation or Actuation()
        if self.scenario.pushed_motor and scene is not None:
            raise ValueError("MockRig: scenario.pushed_motor needs the cheap plant (scene=None)")
        if not self.actuation.nominal and scene is None:
            raise ValueError("MockRig: an actuation needs the PyBullet plant (scene=...)")
        self.command_delay = self.actuation.latency_ticks / config.bus.control_rate
        #: commands on their way to the motors: (time they act, seq, can id, command)
        self.arriving: list[tuple[float, int, int, mit.Command]] = []
        self.mit = None
        if scene is not None and self.actuation.motor == "mit_pd":
            assert self.actuation.max_torque is not None
            scene.release_motors()
            self.mit = MitMotors(
                scene, np.asarray(self.actuation.max_torque), self.actuation.friction
            )

    def fault_active(self) -> bool:
        return time.monotonic() - self.start_time >= self.scenario.fault_at

    def run(self) -> None:
        last = time.monotonic()
        seq = 0
        while not self.stop_event.is_set():
            msg = self.bus.recv(timeout=self.dt)
            now = time.monotonic()
            with self.lock:
                while self.arriving and self.arriving[0][0] <= now:
                    at, _, can_id, command = heapq.heappop(self.arriving)
                    self.motors[can_id].command, self.motors[can_id].last_command = command, at
                while last + self.dt <= now:  # the plant runs in real time
                    if self.scene is None:
                        load = self._gravity_load()
                        pushed = self.scenario.pushed_motor if self.fault_active() else ""
                        for i, m in enumerate(self.motors.values()):
                            m.torque = m.torque_now(last)
                            if pushed and self.names[m.can_id] == pushed:
                                # moved from outside at push_speed, whatever the motor does
                                m.plant.v = (
                                    self.scenario.push_speed * self.transmission_by_id[m.can_id]
                                )
                                m.plant.p += m.plant.v * self.dt
                                continue
                            if m.braked:
                                continue
                            m.plant.advance(m.torque - load[i], self.dt)
                    else:
                        self._step_scene(last)
                    last += self.dt
                if msg is not None:
                    self.frames_in += 1
                    out = self._handle(msg, now)
                    foreign = self.scenario.foreign_commander
                    if (
                        foreign
                        and self.fault_active()
                        and self.names.get(msg.arbitration_id) == foreign
                    ):
                        # another node on the bus commands the same motor (same id, its data)
                        seq += 1
                        payload = msg.arbitration_id.to_bytes(2, "big") + bytes(msg.data)
                        heapq.heappush(self.pending, (now, seq, payload))
                    if out is not None:
                        delay = 0.0
                        if self.fault_active():
                            delay = self.scenario.latency + self.scenario.jitter * self.rng.random()
                        seq += 1
                        heapq.heappush(self.pending, (now + delay, seq, out))
            while self.pending and self.pending[0][0] <= time.monotonic():
                _, _, payload = heapq.heappop(self.pending)
                master = int.from_bytes(payload[:2], "big")
                try:
                    self.bus.send(
                        can.Message(arbitration_id=master, data=payload[2:], is_extended_id=False)
                    )
                    self.replies_out += 1
                except can.CanError:
                    pass
        self.bus.shutdown()

    def _handle(self, msg: can.Message, now: float) -> bytes | None:
        m = self.motors.get(msg.arbitration_id)
        if m is None or len(msg.data) != 8:
            return None
        data = bytes(msg.data)
        sc, active = self.scenario, self.fault_active()
        name = self.names[m.can_id]
        if data in mit.SPECIAL:
            kind = mit.SPECIAL[data]
            if kind == "enable":
                m.enabled = True
                m.braked = False
            elif kind == "disable":
                m.enabled = False
                return None  # no reply while disabled
            elif kind == "set_zero":
                m.plant.p = 0.0
        elif m.enabled:
            command = mit.decode_command(data, m.ranges)
            if self.command_delay > 0:
                self.seq += 1
                heapq.heappush(
                    self.arriving, (now + self.command_delay, self.seq, m.can_id, command)
                )
            else:
                m.command, m.last_command = command, now
        else:
            return None
        if active and name == sc.silent_motor:
            return None
        if active and self.rng.random() < sc.drop_rate:
            return None
        lie = 0.0
        if active and name == sc.lying_motor:
            lie = sc.lying_offset * self.transmission_by_id[m.can_id]
        noise_p, noise_v = self._encoder_error(m)
        reply = m.reply(
            hot=active and name == sc.hot_motor, offset=lie + noise_p, velocity_offset=noise_v
        )
        if active and m.last_reply is not None and self.rng.random() < sc.stale_rate:
            reply = m.last_reply
        m.last_reply = reply
        if active and self.rng.random() < sc.corrupt_rate:
            garbled = bytearray(self.rng.integers(0, 256, 8, dtype=np.uint8).tobytes())
            reply = bytes(garbled)
        return m.master_id.to_bytes(2, "big") + reply

    def _encoder_error(self, m: MockMotor) -> tuple[float, float]:
        """What this motor's encoder adds to the true state [motor units]: noise, and the
        rounding onto a grid coarser than the protocol's."""
        act = self.actuation
        if act.senses_exactly:
            return 0.0, 0.0
        j = list(self.motors).index(m.can_id)
        tr = self.transmissions[j]
        p, v = m.plant.p / tr, m.plant.v / tr  # joint units
        p_seen, v_seen = p, v
        if act.position_noise_std is not None:
            p_seen = p + self.rng.normal(0.0, act.position_noise_std[j])
        if act.velocity_noise_std is not None:
            v_seen = v + self.rng.normal(0.0, act.velocity_noise_std[j])
        if act.position_step is not None and act.position_origin is not None:
            o, st = act.position_origin[j], act.position_step[j]
            p_seen = o + round((p_seen - o) / st) * st
        if act.velocity_step is not None and act.velocity_origin is not None:
            o, st = act.velocity_origin[j], act.velocity_step[j]
            v_seen = o + round((v_seen - o) / st) * st
        return (p_seen - p) * tr, (v_seen - v) * tr

    def _gravity_load(self) -> np.ndarray:
        """The arm's weight on each motor of the cheap plant [motor N m]: the URDF's gravity
        torque at the motors' positions (what the host's feed-forward compensates)."""
        tr = np.array(self.transmissions)
        q = np.array([m.plant.p for m in self.motors.values()]) / tr
        return self.dynamics.gravity(q) / tr

    def _step_scene(self, now: float) -> None:
        """One physics step of the PyBullet plant; motor states follow the joints."""
        assert self.scene is not None
        s = self.scene
        motors = list(self.motors.values())
        tr = np.array(self.transmissions)
        active = np.array([m.enabled and now - m.last_command <= m.command_timeout for m in motors])
        q_cmd = np.array([m.command.p for m in motors]) / tr
        v_cmd = np.array([m.command.v for m in motors]) / tr
        if self.mit is not None:
            act = self.actuation
            assert act.kp is not None and act.kd is not None
            on = active.astype(float)  # a motor without commands goes limp
            tau_ff = np.array([m.command.t for m in motors]) * tr * on
            self.mit.advance(
                q_cmd, v_cmd, np.asarray(act.kp) * on, np.asarray(act.kd) * on, tau_ff, self.dt
            )
        else:
            s.drive_motors(q_cmd, v_cmd, np.array([m.ranges.t_max for m in motors]) * tr, active)
            s.step()
        q, qd = s.joint_states()
        for i, m in enumerate(motors):
            m.plant.p, m.plant.v = float(q[i] * tr[i]), float(qd[i] * tr[i])

    def stop(self) -> None:
        self.stop_event.set()
        self.join(timeout=1.0)

    def __enter__(self) -> MockRig:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


class BusOffWrapper(can.BusABC):
    """A host bus whose sends fail once ``failing`` is set (bus-off injection); a python-can
    bus by its contract: received frames come through ``_recv_internal``."""

    def __init__(self, inner: can.BusABC) -> None:
        self.inner = inner
        self.failing = False
        self.channel_info = "bus-off wrapper"
        super().__init__(channel=getattr(inner, "channel_info", "inner"))

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if self.failing:
            raise can.CanOperationError("bus off (injected)")
        self.inner.send(msg, timeout)

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        # the inner bus already applied its filters (none are set on this wrapper)
        return self.inner.recv(timeout), True

    def shutdown(self) -> None:
        super().shutdown()
        self.inner.shutdown()
