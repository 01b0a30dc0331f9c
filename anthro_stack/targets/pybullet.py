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

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from anthro_stack.control.dynamics import InverseDynamics
from anthro_stack.sim import Scene
from anthro_stack.sim.motors import MitMotors
from anthro_stack.sim.scene import POSITION_GAIN, VELOCITY_GAIN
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


#: standard-normal draws made at once for the encoder noise and for the tick jitter (one
#: draw per read or tick is the cost)
NOISE_BLOCK = 256


def _sensed(x: np.ndarray, noise: np.ndarray, sense: np.ndarray) -> np.ndarray:
    """``x`` (positions or velocities) as the encoders report it: ``x + noise * std`` rounded
    onto ``origin + k * step`` (step 0: not rounded). ``noise``: a standard normal per joint;
    ``sense``: the rows std, step, origin (3 x n)."""
    std, step, origin = sense
    y = x + noise * std
    grid = step > 0.0
    y[grid] = origin[grid] + np.round((y[grid] - origin[grid]) / step[grid]) * step[grid]
    return y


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
        #: the target's clock [s] (:meth:`now`)
        self.t = 0.0
        self.enabled = False
        #: if a list, every written command is appended (for plots of the written stream)
        self.log: list[JointCommand] | None = None
        #: called with the target's time after every control tick (e.g. a camera model)
        self.after_tick: list[Callable[[float], None]] = []
        self.actuation = Actuation()
        self._nominal = self._exact = True
        n = len(scene.indices)
        # The perturbation's state: the encoders' std, step, origin per quantity (2, 3, n), the
        # blocks of noise and jitter draws (noise rows used, jitter draws left), the commands
        # in flight (a ring of latency + 1 rows: position, velocity, acceleration or
        # feed-forward; its oldest row and how many) and the physics step the scene runs at
        # now [s] (a jittered tick changes it).
        self._sense = np.zeros((2, 3, n))
        self._noise = np.zeros((NOISE_BLOCK, 2, n))
        self._noise_used = NOISE_BLOCK
        self._jitter = np.zeros(NOISE_BLOCK)
        self._jitter_left = 0
        self._queue = np.zeros((1, 3, n))
        self._queue_first = self._queue_count = 0
        self._time_step = scene.config.time_step
        self._rng = np.random.default_rng(0)
        self._kp = self._kd = np.zeros(0)
        self._dynamics: InverseDynamics | None = None
        self._mit: MitMotors | None = None
        #: per joint: the MIT gains were capped for stability (see anthro_stack.sim.motors)
        self.gains_capped: tuple[bool, ...] = ()

    def reset(self) -> None:
        """After the scene was rebuilt (a new episode): the arm starts limp, the clock at 0."""
        self.enabled = False
        self.t = 0.0
        self._queue_first = self._queue_count = 0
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
        # (both blocks of draws are drawn anew when first needed)
        self._noise_used, self._jitter_left = NOISE_BLOCK, 0
        self._queue = np.zeros((actuation.latency_ticks + 1, 3, n))
        self._queue_first = self._queue_count = 0
        self._mit = None
        self.gains_capped = ()
        if actuation.motor == "mit_pd":
            assert actuation.max_torque is not None
            self._mit = MitMotors(self.scene, np.asarray(actuation.max_torque), actuation.friction)
            self._kp, self._kd = np.asarray(actuation.kp), np.asarray(actuation.kd)
            self.gains_capped = tuple(bool(x) for x in self._mit.caps(self._kp, self._kd))
            if self._dynamics is None:
                self._dynamics = InverseDynamics(self.scene.robot_spec)

    def enable(self) -> None:
        if self.actuation.motor == "mit_pd":
            self.scene.release_motors()  # torque control: PyBullet's motors off
        else:
            # Position motors with the URDF's velocity caps, holding the measured pose.
            self.scene.engage_position_motors(self.scene.joint_states()[0])
        self.enabled = True

    def disable(self) -> None:
        if self.enabled:
            # Limp: zero-force velocity motors, as a disabled motor would be.
            self.scene.release_motors()
        self.enabled = False

    def read_state(self) -> JointState:
        q, v = self.scene.joint_states()
        if not self._exact:
            if self._noise_used == NOISE_BLOCK:  # standard normals drawn a block at a time
                self._noise = self._rng.standard_normal(self._noise.shape)
                self._noise_used = 0
            noise = self._noise[self._noise_used]
            self._noise_used += 1
            q, v = _sensed(q, noise[0], self._sense[0]), _sensed(v, noise[1], self._sense[1])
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
        # (under the MIT law the host's feed-forward, the URDF model's inverse dynamics of the
        # command, goes with it: computed as it is written, it is the same at any latency)
        position, velocity, third = command.position, command.velocity, command.acceleration
        if self._mit is not None:
            assert self._dynamics is not None
            third = self._dynamics.torque(position, velocity, command.acceleration)
        if act.latency_ticks:
            position, velocity, third = self._in_flight(
                position, velocity, third, act.latency_ticks
            )
        dt = self.dt
        if act.tick_jitter_std > 0:
            if self._jitter_left == 0:  # standard normals drawn a block at a time
                self._jitter = self._rng.standard_normal(NOISE_BLOCK)
                self._jitter_left = NOISE_BLOCK
            self._jitter_left -= 1
            jitter = float(self._jitter[self._jitter_left]) * act.tick_jitter_std / dt
            dt = self.dt * (1.0 + min(max(jitter, -0.5), 0.5))
        if self._mit is not None:
            self._mit.advance(position, velocity, self._kp, self._kd, third, dt)
        else:
            self.scene.set_position_targets(
                position, self.position_gain, self.velocity_gain, qd=velocity, dt=dt
            )
            step = dt / self.steps
            if step != self._time_step:  # one call per jittered tick, none without jitter
                self.scene.set_time_step(step)
                self._time_step = step
            for _ in range(self.steps):
                self.scene.step()
        self.t += dt

    def _in_flight(
        self, position: np.ndarray, velocity: np.ndarray, third: np.ndarray, latency: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A command (its position, velocity and acceleration, or feed-forward under the MIT
        law) joins the commands in flight; returns those of the one written ``latency`` ticks
        ago (the first one until then): rows of the ring, valid for this tick."""
        ring, first, count = self._queue, self._queue_first, self._queue_count
        slot = (first + count) % len(ring)
        ring[slot, 0] = position
        ring[slot, 1] = velocity
        ring[slot, 2] = third
        late = ring[first]
        count += 1
        if count > latency:
            first, count = (first + 1) % len(ring), count - 1
        self._queue_first, self._queue_count = first, count
        return late[0], late[1], late[2]

    def _nominal_time_step(self) -> None:
        if self._time_step != self.scene.config.time_step:
            self.scene.set_time_step(self.scene.config.time_step)
            self._time_step = self.scene.config.time_step

    def now(self) -> float:
        return self.t
