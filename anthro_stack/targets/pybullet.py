"""The PyBullet target: the arm of a :class:`anthro_stack.sim.Scene` under joint position control.

Each :meth:`write` sets the position targets (with the command's velocity as feed-forward,
forces limited by the URDF efforts, speeds capped at the URDF velocity limits) and advances the
physics by one control period. Outside ``sim``, this is the only module that moves the
simulated arm.

An :class:`Actuation` (per episode, :meth:`PyBulletTarget.configure`) makes the plant less
ideal, as a real arm is: commands act late, the tick jitters, an MIT PD motor replaces the
position motor, the joints have friction, and the joint states read back are noisy and
quantized. The nominal :class:`Actuation` is the exact path above, bit for bit. Both run in
the guard's compiled stream too (:meth:`PyBulletTarget.stream`), the same ticks bit for bit.
"""

from __future__ import annotations

import collections
import functools
import math
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np
from numba import njit, typeof, types
from numba.extending import overload

from anthro_stack.bundle import Bundle, BundleType
from anthro_stack.control.dynamics import InverseDynamics
from anthro_stack.sim import Scene, capi
from anthro_stack.sim.motors import MitMotors, mit_tick
from anthro_stack.sim.scene import (
    POSITION_GAIN,
    VELOCITY_GAIN,
    PositionStream,
    stream_drive,
    stream_read,
    stream_step,
)
from anthro_stack.targets import base
from anthro_stack.targets.base import TICK_TOLERANCE, Target, TargetError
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
#: commands of one compiled stream whose feed-forward the MIT law's stream holds (a policy
#: period is 20 ticks; a longer stream goes on in Python ticks after them)
FEED_ROWS = 64


@njit(cache=True)
def standard_normals(  # pragma: no cover - compiled
    rng: np.random.Generator, out: np.ndarray
) -> None:
    """Fill ``out`` (C-contiguous) with ``rng``'s next standard normals in C order: what
    ``out[...] = rng.standard_normal(out.shape)`` puts there, bit for bit, and ``rng`` is left
    where NumPy leaves it (numba's Generator shares the bit generator's state; checked in
    ``tests/targets/test_pybullet_target.py``). The encoders' and the jitter's blocks are
    drawn with it on both paths, so a compiled stream draws them where a Python tick would."""
    flat = out.reshape(-1)
    for i in range(flat.size):
        flat[i] = rng.standard_normal()


@njit(cache=True)
def _sense_into(  # pragma: no cover - compiled
    q: np.ndarray,
    v: np.ndarray,
    noise: np.ndarray,
    sense: np.ndarray,
    q_out: np.ndarray,
    v_out: np.ndarray,
) -> None:
    """Positions and velocities as the encoders report them, into ``q_out``, ``v_out`` (which
    may be ``q``, ``v``): ``x + noise * std`` rounded onto ``origin + k * step`` (step 0: not
    rounded). ``noise``: (2, n) standard normals; ``sense``: (2, 3, n), per quantity
    (positions, velocities) the rows std, step, origin (one array, not six: each argument of a
    compiled call costs its dispatch)."""
    for k in range(2):
        x = q if k == 0 else v
        out = q_out if k == 0 else v_out
        for i in range(x.shape[0]):
            y = x[i] + noise[k, i] * sense[k, 0, i]
            step = sense[k, 1, i]
            if step > 0.0:
                origin = sense[k, 2, i]
                y = origin + np.round((y - origin) / step) * step
            out[i] = y


@njit(cache=True)
def _sense_state(  # pragma: no cover - compiled
    q: np.ndarray, v: np.ndarray, noise: np.ndarray, sense: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_sense_into` new arrays."""
    qo = np.empty_like(q)
    vo = np.empty_like(v)
    _sense_into(q, v, noise, sense, qo, vo)
    return qo, vo


class _StreamData(NamedTuple):
    scene: PositionStream
    clock: np.ndarray  # the target's clock [s] and its control period [s] (the target's own)
    steps: int  # physics steps per control tick


class _PerturbedStreamData(NamedTuple):
    """The stream of a perturbed episode on the position motors: the target's own arrays, which
    its Python path reads and writes too (so a tick may go either way)."""

    scene: PositionStream
    clock: np.ndarray
    steps: int
    exact: bool  # the encoders read the state as it is
    sense: np.ndarray  # (2, 3, n): _sense_into's
    noise: np.ndarray  # (NOISE_BLOCK, 2, n): the block of encoder noise
    jitter: np.ndarray  # (NOISE_BLOCK,): the block of tick-jitter draws
    draws: np.ndarray  # int64 (2): noise rows used, jitter draws left
    rng: np.random.Generator  # the episode's: draws the next blocks
    jitter_std: float  # [s]
    latency: int  # [ticks]
    queue: np.ndarray  # (latency + 1, 3, n): the commands in flight (position, velocity, acc.)
    queue_at: np.ndarray  # int64 (2): the oldest's row, how many
    time_step: np.ndarray  # (1,): the physics step the scene runs at now [s]
    due: np.ndarray  # (1,): the earliest time an after-tick hook in Python acts [s]
    hook: Bundle  # the after-tick hook the stream runs itself (base.tick_hook), or _no_hook()
    # the MIT law (mit_pd; empty or unused on the position motors)
    mit: bool
    feed: np.ndarray  # (FEED_ROWS, n): the feed-forward of the stream's commands [N m; N]
    planned: np.ndarray  # (FEED_ROWS, n): those commands' positions (checked at each write)
    feed_at: np.ndarray  # int64 (2): the next row, how many
    kp: np.ndarray  # the capped gains
    kd: np.ndarray
    hand_on: bool
    max_torque: np.ndarray
    no_load_speed: np.ndarray
    friction: float
    inertia: np.ndarray
    substeps: int
    nominal_step: float  # [s]


def _data_class(data: types.Type) -> type | None:
    """The tuple class a :class:`~anthro_stack.bundle.Bundle` type holds (one argument to
    dispatch: a ``NamedTuple`` itself costs 3.3 µs a call,
    ``docs/results/diagnostics/dispatch_cost.py``), or None."""
    if not isinstance(data, BundleType):
        return None
    return getattr(data.field_dict["values"], "instance_class", None)


def _is_stream_data(data: types.Type) -> bool:
    """Whether ``data`` is the type of what :meth:`PyBulletTarget.stream` returns on the
    nominal path: a :class:`~anthro_stack.bundle.Bundle` of a :class:`_StreamData`."""
    return _data_class(data) is _StreamData


def _is_perturbed_data(data: types.Type) -> bool:
    """... on a perturbed episode's: a Bundle of a :class:`_PerturbedStreamData`."""
    return _data_class(data) is _PerturbedStreamData


class _NoHook(NamedTuple):
    """No after-tick hook in the stream."""


@functools.cache
def _no_hook() -> Bundle:
    """The compiled hook of a stream without one."""
    return Bundle(_NoHook())


@overload(base.tick_hook)
def _no_tick_hook(hook, t):
    if _data_class(hook) is _NoHook:
        return lambda hook, t: True
    return None


@overload(base.tick_hook_ready)
def _no_tick_hook_ready(hook):
    if _data_class(hook) is _NoHook:
        return lambda hook: True
    return None


@njit(cache=True)
def _jittered(d: _PerturbedStreamData) -> float:  # pragma: no cover - compiled
    """The next tick's duration [s] (its draw taken): :meth:`PyBulletTarget._write_perturbed`'s."""
    dt = d.clock[1]
    if d.jitter_std > 0:
        if d.draws[1] == 0:
            standard_normals(d.rng, d.jitter)
            d.draws[1] = d.jitter.size
        d.draws[1] -= 1
        jitter = d.jitter[d.draws[1]] * d.jitter_std / dt
        dt = d.clock[1] * (1.0 + min(max(jitter, -0.5), 0.5))
    return dt


@overload(base.stream_read)
def _stream_read(data, q, qd):
    if _is_stream_data(data):
        return lambda data, q, qd: stream_read(data.values.scene, q, qd)
    if not _is_perturbed_data(data):
        return None

    def read(data, q, qd):
        # PyBulletTarget.read_state: the joints, then the encoders' noise and grid
        d = data.values
        if not stream_read(d.scene, q, qd):
            return False
        if not d.exact:
            if d.draws[0] == d.noise.shape[0]:
                standard_normals(d.rng, d.noise)
                d.draws[0] = 0
            _sense_into(q, qd, d.noise[d.draws[0]], d.sense, q, qd)
            d.draws[0] += 1
        return True

    return read


@overload(base.stream_write)
def _stream_write(data, q, qd):
    if _is_stream_data(data):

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
    if not _is_perturbed_data(data):
        return None

    def write_perturbed(data, q, qd):
        # PyBulletTarget._write_perturbed: the command of latency ticks ago (with its
        # feed-forward under the MIT law), the tick's jittered duration, its physics steps,
        # the clock
        d = data.values
        third = d.feed[0]  # (the MIT law's feed-forward; the position motors read none)
        if d.mit:
            row = d.feed_at[0]
            d.feed_at[0] += 1
            for i in range(q.size):
                if q[i] != d.planned[row, i]:
                    return False  # (not the command before_stream was given: never written)
            third = d.feed[row]
        position, velocity = q, qd
        if d.latency > 0:
            rows = d.latency + 1
            first, count = d.queue_at[0], d.queue_at[1]
            slot = (first + count) % rows
            for i in range(q.size):
                d.queue[slot, 0, i] = q[i]
                d.queue[slot, 1, i] = qd[i]
                d.queue[slot, 2, i] = third[i] if d.mit else 0.0
            count += 1
            position, velocity, third = d.queue[first, 0], d.queue[first, 1], d.queue[first, 2]
            if count > d.latency:
                first, count = (first + 1) % rows, count - 1
            d.queue_at[0], d.queue_at[1] = first, count
        dt = _jittered(d)
        if d.mit:
            if not mit_tick(
                d.scene, position, velocity, third, d.kp, d.kd, d.hand_on, d.max_torque,
                d.no_load_speed, d.friction, d.inertia, d.substeps, d.nominal_step, dt,
            ):  # fmt: skip
                return False
            d.clock[0] += dt
            return base.tick_hook(d.hook, d.clock[0])
        if not stream_drive(d.scene, position, velocity, dt):
            return False
        step = dt / d.steps
        if step != d.time_step[0]:
            if not capi.set_time_step(d.scene.handle, step):
                return False
            d.time_step[0] = step
        for _ in range(d.steps):
            if not stream_step(d.scene):
                return False
        d.clock[0] += dt
        return base.tick_hook(d.hook, d.clock[0])

    return write_perturbed


@overload(base.stream_now)
def _stream_now(data):
    if _is_stream_data(data) or _is_perturbed_data(data):
        return lambda data: data.values.clock[0]
    return None


@overload(base.stream_ready)
def _stream_ready(data):
    if _is_stream_data(data):
        return lambda data: True
    if not _is_perturbed_data(data):
        return None

    def ready(data):
        # not after a tick at which an after-tick hook in Python acts (after_stream runs it;
        # new blocks of draws come from the generator in the stream itself)
        d = data.values
        if not base.tick_hook_ready(d.hook):
            return False
        if d.mit and d.feed_at[0] == d.feed_at[1]:
            return False  # (no feed-forward for this tick: before_stream was not given it)
        return d.clock[0] + TICK_TOLERANCE < d.due[0]

    return ready


class TickHook(Protocol):
    """An after-tick hook (:attr:`PyBulletTarget.after_tick`) that says when it acts, so the
    compiled stream can run the ticks in between (a plain callable makes every tick a Python
    one)."""

    def __call__(self, t: float) -> None:
        """After the tick that ends at ``t`` [s]."""

    def next_due(self) -> float:
        """The earliest ``t`` [s] at which a call does anything: a call at ``t`` with
        ``t + TICK_TOLERANCE < next_due()`` does nothing (-inf: every call may act)."""

    # A hook may also offer ``stream_hook() -> Bundle | None``: its call in compiled code
    # (``base.tick_hook`` on that bundle), which the stream runs after every tick itself.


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
        #: called with the target's time after every control tick (e.g. a camera model); a
        #: :class:`TickHook` leaves the ticks it does not act at to the compiled stream
        self.after_tick: list[collections.abc.Callable[[float], None]] = []
        self.actuation = Actuation()
        self._nominal = self._exact = True
        n = len(scene.indices)
        # The perturbation's state, one set of arrays for the Python ticks and the compiled
        # stream (_PerturbedStreamData): the encoders' std, step, origin per quantity (2, 3, n),
        # the blocks of noise and jitter draws and how far each is used, the commands in
        # flight (a ring of latency + 1 rows: position, velocity, acceleration) and where its
        # oldest is, the physics step the scene runs at now [s] (a jittered tick changes it)
        # and the earliest time an after-tick hook acts [s].
        self._sense = np.zeros((2, 3, n))
        self._noise = np.zeros((NOISE_BLOCK, 2, n))
        self._jitter = np.zeros(NOISE_BLOCK)
        self._draws = np.array([NOISE_BLOCK, 0], dtype=np.int64)
        self._queue = np.zeros((1, 3, n))
        self._queue_at = np.zeros(2, dtype=np.int64)
        self._time_step = np.array([scene.config.time_step])
        self._due = np.array([math.inf])
        # the MIT law's stream: the feed-forward and the positions of the commands the guard
        # hands over before a stream (before_stream), the next row and how many
        self._feed = np.zeros((FEED_ROWS, n))
        self._planned = np.zeros((FEED_ROWS, n))
        self._feed_at = np.zeros(2, dtype=np.int64)
        self._perturbed: Bundle | None = None
        self._perturbed_for: tuple[int, int, Bundle] | None = None
        self._configured = 0
        self._rng = np.random.default_rng(0)
        for block in (self._noise, self._jitter):  # (the draws' kernel loaded now, once)
            signature = (typeof(self._rng), typeof(block))
            if signature not in standard_normals.overloads:
                standard_normals.compile(signature)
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
        self._queue_at[:] = 0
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
        self._draws[:] = (NOISE_BLOCK, 0)  # (both blocks drawn anew when first needed)
        self._queue = np.zeros((actuation.latency_ticks + 1, 3, n))
        self._queue_at[:] = 0
        self._feed_at[:] = 0
        self._configured += 1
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
        while enabled with no :attr:`log`, where the scene has a C-API client (``Scene.capi``):
        on the nominal path with no :attr:`after_tick` hooks, and on a perturbed episode's
        (latency, jitter, the encoders' noise and grid; the position motors or the MIT law,
        whose feed-forward comes from :meth:`before_stream`) where every hook is a
        :class:`TickHook`: the first one's compiled form, where it has one, runs after each
        streamed tick; the stream stops after a tick at which another acts
        (:meth:`after_stream`). None otherwise."""
        if not (self.enabled and self.log is None) or self.scene.capi is None:
            return None
        if self._nominal and not self.after_tick:
            if self._stream is None or self._stream_build != self.scene.builds:
                scene = self.scene.position_stream(self.position_gain, self.velocity_gain)
                if scene is None:
                    return None
                self._stream = Bundle(_StreamData(scene, self._clock, self.steps))
                self._stream_build = self.scene.builds
            return self._stream
        if not self._hooks_due():
            return None
        hook = self._compiled_hook()[1]
        built = (self.scene.builds, self._configured, hook)
        if self._perturbed is None or self._perturbed_for != built:
            scene = self.scene.position_stream(self.position_gain, self.velocity_gain)
            if scene is None:
                return None
            a = self.actuation
            if self._mit is not None:
                mit = (True, self._feed, self._planned, self._feed_at,
                       *self._mit.tick_args(self._kp, self._kd))  # fmt: skip
            else:
                none = np.zeros(0)
                mit = (False, self._feed, self._planned, self._feed_at, none, none, False,
                       none, none, 0.0, none, 0, 0.0)  # fmt: skip
            self._perturbed = Bundle(_PerturbedStreamData(
                scene, self._clock, self.steps, self._exact, self._sense, self._noise,
                self._jitter, self._draws, self._rng, float(a.tick_jitter_std),
                int(a.latency_ticks),
                self._queue, self._queue_at, self._time_step, self._due, hook, *mit,
            ))  # fmt: skip
            self._perturbed_for = built
        return self._perturbed

    def wants_commands_ahead(self) -> bool:
        """Under the MIT law: its compiled write needs each command's feed-forward (the URDF
        model's inverse dynamics, Pinocchio's, in Python), computed in :meth:`before_stream`."""
        return self._mit is not None

    def before_stream(self, commands: np.ndarray) -> None:
        """The feed-forward of the first :data:`FEED_ROWS` of ``commands`` (k x 3 x n: position,
        velocity, acceleration), for the compiled stream's MIT writes that follow (each checks
        it writes the command its row was computed for)."""
        assert self._dynamics is not None  # (set with the MIT law: wants_commands_ahead)
        k = min(len(commands), FEED_ROWS)
        for i in range(k):
            c = commands[i]
            self._feed[i] = self._dynamics.torque(c[0], c[1], c[2])
            self._planned[i] = c[0]
        self._feed_at[:] = (0, k)

    def after_stream(self) -> None:
        """The after-tick hooks in Python, where one acts at the last streamed tick (the stream
        stops there: :func:`~anthro_stack.targets.base.stream_ready`; the compiled hook has
        run in the stream)."""
        t = self.t
        if self.after_tick and t + TICK_TOLERANCE >= self._due[0]:
            compiled = self._compiled_hook()[0]
            for hook in self.after_tick:
                if hook is not compiled:
                    hook(t)
            self._hooks_due()

    def _compiled_hook(self) -> tuple[object | None, Bundle]:
        """The hook the stream runs itself and its compiled data: the first of
        :attr:`after_tick` where it offers one (``stream_hook()``: a
        :func:`~anthro_stack.targets.base.tick_hook` bundle; the first, so the hooks run in
        their order on both paths), else (None, a bundle of no hook)."""
        if self.after_tick:
            first = self.after_tick[0]
            offer = getattr(first, "stream_hook", None)
            data = offer() if offer is not None else None
            if data is not None:
                return first, data
        return None, _no_hook()

    def _hooks_due(self) -> bool:
        """The earliest time an after-tick hook in Python acts, for the stream (:attr:`_due`);
        False where a hook does not say (not a :class:`TickHook`)."""
        due = math.inf
        compiled = self._compiled_hook()[0]
        for hook in self.after_tick:
            if hook is compiled:
                continue
            next_due = getattr(hook, "next_due", None)
            if next_due is None:
                return False
            due = min(due, next_due())
        self._due[0] = due
        return True

    def disable(self) -> None:
        if self.enabled:
            # Limp: zero-force velocity motors, as a disabled motor would be.
            self.scene.release_motors()
        self.enabled = False

    def read_state(self) -> JointState:
        q, v = self.scene.joint_states()
        if not self._exact:
            draws = self._draws
            if draws[0] == NOISE_BLOCK:
                standard_normals(self._rng, self._noise)
                draws[0] = 0
            noise = self._noise[draws[0]]
            draws[0] += 1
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
            draws = self._draws
            if draws[1] == 0:  # standard normals drawn a block at a time (per-call cost)
                standard_normals(self._rng, self._jitter)
                draws[1] = NOISE_BLOCK
            draws[1] -= 1
            jitter = float(self._jitter[draws[1]]) * act.tick_jitter_std / dt
            dt = self.dt * (1.0 + min(max(jitter, -0.5), 0.5))
        if self._mit is not None:
            self._mit.advance(position, velocity, self._kp, self._kd, third, dt)
        else:
            self.scene.set_position_targets(
                position, self.position_gain, self.velocity_gain, qd=velocity, dt=dt
            )
            step = dt / self.steps
            if step != self._time_step[0]:  # one call per jittered tick, none without jitter
                self.scene.set_time_step(step)
                self._time_step[0] = step
            for _ in range(self.steps):
                self.scene.step()
        self.t += dt

    def _in_flight(
        self, position: np.ndarray, velocity: np.ndarray, third: np.ndarray, latency: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A command (its position, velocity and acceleration, or feed-forward under the MIT
        law) joins the commands in flight; returns those of the one written ``latency`` ticks
        ago (the first one until then): rows of the ring, valid for this tick."""
        ring, at = self._queue, self._queue_at
        first, count = int(at[0]), int(at[1])
        slot = (first + count) % len(ring)
        ring[slot, 0] = position
        ring[slot, 1] = velocity
        ring[slot, 2] = third
        late = ring[first]
        count += 1
        if count > latency:
            first, count = (first + 1) % len(ring), count - 1
        at[:] = (first, count)
        return late[0], late[1], late[2]

    def _nominal_time_step(self) -> None:
        if self._time_step[0] != self.scene.config.time_step:
            self.scene.set_time_step(self.scene.config.time_step)
            self._time_step[0] = self.scene.config.time_step

    def now(self) -> float:
        return self.t
