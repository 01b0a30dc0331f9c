"""The PyBullet target: the arm of a :class:`anthro_stack.sim.Scene` under joint position control.

Each :meth:`write` sets the position targets (with the command's velocity as feed-forward,
forces limited by the URDF efforts, speeds capped at the URDF velocity limits) and advances the
physics by one control period. Outside ``sim``, this is the only module that moves the
simulated arm.

An :class:`Actuation` (per episode, :meth:`PyBulletTarget.configure`) makes the plant less
ideal, as a real arm is: commands act late, the tick jitters, an MIT PD motor replaces the
position motor, the joints have friction, and the joint states read back are noisy and
quantized. The nominal :class:`Actuation` is the exact path above, bit for bit.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit, types
from numba.extending import overload

from anthro_stack.bundle import Bundle, BundleType
from anthro_stack.control.dynamics import InverseDynamics
from anthro_stack.sim import Scene
from anthro_stack.sim.motors import MitMotors
from anthro_stack.sim.scene import (
    POSITION_GAIN,
    VELOCITY_GAIN,
    PositionStream,
    stream_drive,
    stream_read,
    stream_step,
)
from anthro_stack.targets import base
from anthro_stack.targets.base import Target, TargetError
from anthro_stack.types import JointCommand, JointState


@dataclass(frozen=True)
class Actuation:
    """How written commands become motion, and how the joints are measured (per episode).

    Attributes:
        latency_ticks: a written command acts this many control ticks later [ticks].
        tick_jitter_std: std of a tick's real duration around the nominal period [s]
            (clipped to +-50 %).
        motor: "position" (PyBullet's position motors) or "mit_pd" (the MIT law
            tau = kp (q* - q) + kd (v* - v) + tau_ff, clipped to ``max_torque``, with the
            host's feed-forward tau_ff the URDF model's inverse dynamics of the command,
            :class:`anthro_stack.control.dynamics.InverseDynamics`).
        kp, kd, max_torque: per joint, for "mit_pd" [N m/rad, N m s/rad, N m; N/m, N s/m, N
            for the hand].
        friction: Coulomb friction on every joint [N m; N for the hand], under the MIT law
            (a position motor, stiff up to the joint's effort, absorbs it).
        position_noise_std, velocity_noise_std: per joint, the std of Gaussian noise on the
            read joint state [rad, m; rad/s, m/s]; None = none.
        position_step, position_origin, velocity_step, velocity_origin: per joint, the grid
            the read state is rounded to (``origin + k * step``); None = exact.
    """

    latency_ticks: int = 0
    tick_jitter_std: float = 0.0
    motor: str = "position"
    kp: tuple[float, ...] | None = None
    kd: tuple[float, ...] | None = None
    max_torque: tuple[float, ...] | None = None
    friction: float = 0.0
    position_noise_std: tuple[float, ...] | None = None
    velocity_noise_std: tuple[float, ...] | None = None
    position_step: tuple[float, ...] | None = None
    position_origin: tuple[float, ...] | None = None
    velocity_step: tuple[float, ...] | None = None
    velocity_origin: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.latency_ticks < 0:
            raise ValueError(f"Actuation.latency_ticks must be >= 0, got {self.latency_ticks}")
        if self.motor not in ("position", "mit_pd"):
            raise ValueError(f"Actuation.motor={self.motor!r}; valid: position, mit_pd")
        if self.motor == "mit_pd" and None in (self.kp, self.kd, self.max_torque):
            raise ValueError("Actuation.motor='mit_pd' needs kp, kd and max_torque per joint")
        for name in ("tick_jitter_std", "friction"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"Actuation.{name} must be >= 0, got {getattr(self, name)}")
        for name in ("position_noise_std", "velocity_noise_std"):
            stds = getattr(self, name)
            if stds is not None and not all(x >= 0 for x in stds):
                raise ValueError(f"Actuation.{name} must be >= 0 per joint, got {stds}")

    @property
    def nominal(self) -> bool:
        return self == Actuation()

    @property
    def senses_exactly(self) -> bool:
        return (
            self.position_noise_std is None
            and self.velocity_noise_std is None
            and self.position_step is None
            and self.velocity_step is None
        )


#: standard-normal draws made at once for the encoder noise (one draw per read is the cost)
NOISE_BLOCK = 256


@njit(cache=True)
def _sense_state(  # pragma: no cover - compiled
    q: np.ndarray, v: np.ndarray, noise: np.ndarray, sense: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities as the encoders report them: ``x + noise * std`` rounded onto
    ``origin + k * step`` (step 0: not rounded). ``noise``: (2, n) standard normals;
    ``sense``: (2, 3, n), per quantity (positions, velocities) the rows std, step, origin (one
    array, not six: each argument of a compiled call costs its dispatch)."""
    qo = np.empty_like(q)
    vo = np.empty_like(v)
    for k in range(2):
        x = q if k == 0 else v
        out = qo if k == 0 else vo
        for i in range(x.shape[0]):
            y = x[i] + noise[k, i] * sense[k, 0, i]
            step = sense[k, 1, i]
            if step > 0.0:
                origin = sense[k, 2, i]
                y = origin + np.round((y - origin) / step) * step
            out[i] = y
    return qo, vo


class _StreamData(NamedTuple):
    scene: PositionStream
    clock: np.ndarray  # the target's clock [s] and its control period [s] (the target's own)
    steps: int  # physics steps per control tick


def _is_stream_data(data: types.Type) -> bool:
    """Whether ``data`` is the type of what :meth:`PyBulletTarget.stream` returns: a
    :class:`~anthro_stack.bundle.Bundle` of a :class:`_StreamData` (one argument to dispatch:
    the ``NamedTuple`` itself costs 3.3 µs a call,
    ``docs/results/diagnostics/dispatch_cost.py``)."""
    if not isinstance(data, BundleType):
        return False
    return getattr(data.field_dict["values"], "instance_class", None) is _StreamData


@overload(base.stream_read)
def _stream_read(data, q, qd):
    if _is_stream_data(data):
        return lambda data, q, qd: stream_read(data.values.scene, q, qd)
    return None


@overload(base.stream_write)
def _stream_write(data, q, qd):
    if not _is_stream_data(data):
        return None

    def write(data, q, qd):
        # PyBulletTarget.write on the nominal path: the targets, the physics steps, the clock
        d = data.values
        if not stream_drive(d.scene, q, qd, d.clock[1]):
            return False
        for _ in range(d.steps):
            if not stream_step(d.scene):
                return False
        d.clock[0] += d.clock[1]
        return True

    return write


@overload(base.stream_now)
def _stream_now(data):
    if _is_stream_data(data):
        return lambda data: data.values.clock[0]
    return None


class PyBulletTarget(Target):
    """Drive ``scene``'s arm.

    Args:
        scene: the PyBullet scene holding the arm.
        physics_steps_per_tick: physics steps per control tick (1 when control rate = physics).
        position_gain, velocity_gain: PyBullet's position-control gains [1] (PyBullet's
            defaults; the command's velocity is fed forward).
    """

    def __init__(
        self,
        scene: Scene,
        physics_steps_per_tick: int = 1,
        position_gain: float = POSITION_GAIN,
        velocity_gain: float = VELOCITY_GAIN,
    ) -> None:
        if physics_steps_per_tick < 1:
            raise ValueError(f"physics_steps_per_tick must be >= 1, got {physics_steps_per_tick}")
        self.scene = scene
        self.steps = physics_steps_per_tick
        self.dt = scene.config.time_step * physics_steps_per_tick
        self.position_gain = position_gain
        self.velocity_gain = velocity_gain
        # the clock [s] and the control period [s]: one array, shared with the compiled stream
        self._clock = np.array([0.0, self.dt])
        self._stream: Bundle | None = None
        self._stream_build = 0
        self.enabled = False
        #: if a list, every written command is appended (for plots of the written stream)
        self.log: list[JointCommand] | None = None
        #: called with the target's time after every control tick (e.g. a camera model)
        self.after_tick: list[collections.abc.Callable[[float], None]] = []
        self.actuation = Actuation()
        self._nominal = self._exact = True
        #: (2, 3, n): per quantity (positions, velocities) the encoders' std, step, origin
        self._sense = np.zeros((2, 3, 0))
        self._noise = np.zeros((0, 2, 8))
        self._noise_i = 0
        self._jitter: list[float] = []
        #: the physics step the scene runs at now [s] (a jittered tick changes it)
        self._time_step = scene.config.time_step
        self._rng = np.random.default_rng(0)
        self._queue: collections.deque[JointCommand] = collections.deque()
        self._kp = self._kd = np.zeros(0)
        self._dynamics: InverseDynamics | None = None
        self._mit: MitMotors | None = None
        #: per joint: the MIT gains were capped for stability (see anthro_stack.sim.motors)
        self.gains_capped: tuple[bool, ...] = ()

    @property
    def t(self) -> float:
        """The target's clock [s] (:meth:`now`)."""
        return float(self._clock[0])

    @t.setter
    def t(self, value: float) -> None:
        self._clock[0] = value

    def reset(self) -> None:
        """After the scene was rebuilt (a new episode): the arm starts limp, the clock at 0."""
        self.enabled = False
        self.t = 0.0
        self._queue.clear()
        self._nominal_time_step()

    def configure(self, actuation: Actuation, rng: np.random.Generator) -> None:
        """This episode's actuation and sensing (after :meth:`reset`, before enabling);
        ``rng`` draws the noise. The MIT law runs through
        :class:`anthro_stack.sim.motors.MitMotors` (substepped, gains capped for stability:
        :attr:`gains_capped` says where)."""
        self.actuation = actuation
        self._rng = rng
        self._nominal_time_step()  # a jittered episode's last tick may have changed it
        self._nominal = actuation.nominal
        self._exact = actuation.senses_exactly
        n = len(self.scene.indices)

        def arr(x: tuple[float, ...] | None) -> np.ndarray:
            return np.zeros(n) if x is None else np.asarray(x, dtype=float)

        # per read: (std, grid step, grid origin) of positions and of velocities
        a = actuation
        self._sense = np.array([
            [arr(a.position_noise_std), arr(a.position_step), arr(a.position_origin)],
            [arr(a.velocity_noise_std), arr(a.velocity_step), arr(a.velocity_origin)],
        ])  # fmt: skip
        if not self._exact:  # compile (or load) the sensing kernel now, not on the first read
            _sense_state(np.zeros(n), np.zeros(n), np.zeros((2, n)), self._sense)
        self._noise = np.zeros((0, 2, n))
        self._noise_i = 0
        self._jitter = []
        self._mit = None
        self.gains_capped = ()
        if actuation.motor == "mit_pd":
            assert actuation.max_torque is not None
            self._mit = MitMotors(self.scene, np.asarray(actuation.max_torque), actuation.friction)
            self._kp, self._kd = np.asarray(actuation.kp), np.asarray(actuation.kd)
            self.gains_capped = tuple(bool(x) for x in self._mit.caps(self._kp, self._kd))
            if self._dynamics is None:
                self._dynamics = InverseDynamics()

    def enable(self) -> None:
        if self.actuation.motor == "mit_pd":
            self.scene.release_motors()  # torque control: PyBullet's motors off
        else:
            # Position motors with the URDF's velocity caps, holding the measured pose.
            self.scene.engage_position_motors(self.scene.joint_states()[0])
        self.enabled = True

    def stream(self) -> Bundle | None:
        """The compiled per-tick I/O (:func:`anthro_stack.targets.base.stream_read` & co.)
        on the nominal path (exact sensing, the position motors,
        no latency or jitter), while enabled with no :attr:`log` and no :attr:`after_tick`
        hooks; None otherwise or where the scene has no C-API client (``Scene.capi``)."""
        if not (self.enabled and self._nominal and self.log is None and not self.after_tick):
            return None
        if self.scene.capi is None:  # none here, or the scene was closed
            return None
        if self._stream is None or self._stream_build != self.scene.builds:
            scene = self.scene.position_stream(self.position_gain, self.velocity_gain)
            if scene is None:
                return None
            self._stream = Bundle(_StreamData(scene, self._clock, self.steps))
            self._stream_build = self.scene.builds
        return self._stream

    def disable(self) -> None:
        if self.enabled:
            # Limp: zero-force velocity motors, as a disabled motor would be.
            self.scene.release_motors()
        self.enabled = False

    def read_state(self) -> JointState:
        q, v = self.scene.joint_states()
        if not self._exact:
            if self._noise_i == len(self._noise):
                self._noise = self._rng.standard_normal((NOISE_BLOCK, 2, len(q)))
                self._noise_i = 0
            noise = self._noise[self._noise_i]
            self._noise_i += 1
            q, v = _sense_state(q, v, noise, self._sense)
        return JointState(q, v, self.t)

    def write(self, command: JointCommand) -> None:
        if not self.enabled:
            raise TargetError("PyBulletTarget.write while disabled; call enable() first")
        if self.log is not None:
            self.log.append(command)
        act = self.actuation
        if self._nominal:
            self.scene.set_position_targets(
                command.position,
                self.position_gain,
                self.velocity_gain,
                qd=command.velocity,
                dt=self.dt,
            )
            for _ in range(self.steps):
                self.scene.step()
            self.t += self.dt
        else:
            self._write_perturbed(command, act)
        for hook in self.after_tick:
            hook(self.t)

    def _write_perturbed(self, command: JointCommand, act: Actuation) -> None:
        if act.latency_ticks:
            self._queue.append(command)
            # the command written latency_ticks ticks ago (the first one until then)
            late = len(self._queue) > act.latency_ticks
            command = self._queue.popleft() if late else self._queue[0]
        dt = self.dt
        if act.tick_jitter_std > 0:
            if not self._jitter:  # standard normals drawn a block at a time (per-call cost)
                self._jitter = self._rng.standard_normal(NOISE_BLOCK).tolist()
            jitter = self._jitter.pop() * act.tick_jitter_std / dt
            dt = self.dt * (1.0 + min(max(jitter, -0.5), 0.5))
        if self._mit is not None:
            assert self._dynamics is not None
            # the host's feed-forward: the URDF model's inverse dynamics of the command
            tau_ff = self._dynamics.torque(command.position, command.velocity, command.acceleration)
            self._mit.advance(command.position, command.velocity, self._kp, self._kd, tau_ff, dt)
        else:
            self.scene.set_position_targets(
                command.position,
                self.position_gain,
                self.velocity_gain,
                qd=command.velocity,
                dt=dt,
            )
            step = dt / self.steps
            if step != self._time_step:  # one call per jittered tick, none without jitter
                self.scene.set_time_step(step)
                self._time_step = step
            for _ in range(self.steps):
                self.scene.step()
        self.t += dt

    def _nominal_time_step(self) -> None:
        if self._time_step != self.scene.config.time_step:
            self.scene.set_time_step(self.scene.config.time_step)
            self._time_step = self.scene.config.time_step

    def now(self) -> float:
        return self.t
