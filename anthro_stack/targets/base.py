"""The Target interface: a robot (simulated or real) that takes periodic joint commands.

Semantics every target follows (designed for the CAN target as much as for PyBullet):

- **Periodic commands.** The safety guard calls :meth:`Target.write` once per control tick, at
  the control rate, for as long as the target is enabled - also while holding still. Real motor
  firmware (MIT mode) goes limp when commands stop, so "hold" is a command stream, not silence.
  :meth:`write` must not block longer than one control period.
- **Feedback may be late or missing.** :meth:`read_state` returns the latest state the target
  has, never blocking; its ``timestamp`` (on the target's clock, :meth:`now`) says how old it is.
  The guard, not the target, decides what is too old.
- **Faults.** :meth:`faults` lists current fault conditions (a motor silent, over-temperature,
  bus error, ...) as short strings; empty means healthy. A failed send raises
  :class:`TargetError` from :meth:`write`.
- **Enable and disable can fail** and raise :class:`TargetError`. :meth:`disable` must be safe
  to call in any state (it is called on close, on exceptions and on e-stop).
- Targets are context managers: leaving the block disables and closes.

Units: rad, rad/s (arm), m, m/s (hand opening), s. Joint order: ``anthro_stack.robot.JOINTS``.
Only :class:`anthro_stack.safety.guard.SafetyGuard` calls :meth:`write`.
"""

from __future__ import annotations

import abc
from typing import Any

from anthro_stack.types import JointCommand, JointState

#: times on the control tick's grid compare within this [s]: an after-tick hook due at ``t``
#: acts at a tick that ends within it (a camera's frames, ``envs/object_sensor.py``)
TICK_TOLERANCE = 1e-9


class TargetError(RuntimeError):
    """A target could not do what was asked (enable, disable, send)."""


# The compiled per-tick I/O of a target, for the guard's compiled stream of plain ticks
# (:meth:`anthro_stack.safety.guard.SafetyGuard.stream`; the command layer's joint read for an
# action and the env's observation read through ``stream_read`` too). A target that offers
# one returns its data from :meth:`Target.stream`, and implements these four functions for
# that data's type with numba's ``overload`` (so the guard's loop compiles, and caches,
# against the target's code without importing it). Each does what the target's method of the
# same role does, bit for bit. The stream stands for a state the Python path would read fresh,
# with no faults and no age: a target offers one only while that holds.


def stream_read(data: Any, q: Any, qd: Any) -> bool:
    """:meth:`Target.read_state` into ``q``, ``qd`` (False: no state, nothing written)."""
    raise NotImplementedError("compiled only: a target implements it with numba's overload")


def stream_write(data: Any, q: Any, qd: Any) -> bool:
    """:meth:`Target.write` of position ``q`` with feed-forward velocity ``qd`` (False: the
    write failed)."""
    raise NotImplementedError("compiled only: a target implements it with numba's overload")


def stream_now(data: Any) -> float:
    """:meth:`Target.now`."""
    raise NotImplementedError("compiled only: a target implements it with numba's overload")


def stream_ready(data: Any) -> bool:
    """Whether the next tick can go through the compiled I/O: False where the target's Python
    path has work first (:meth:`Target.after_stream` for the last tick, or state the compiled
    code cannot make); the guard's own tick takes it."""
    raise NotImplementedError("compiled only: a target implements it with numba's overload")


# A target's after-tick hook in compiled code (a camera on the cube,
# ``envs/object_sensor.py``): a target's compiled write calls ``tick_hook`` after its tick
# where the hook gave it compiled data, and its ``stream_ready`` asks ``tick_hook_ready``. The
# hook implements both for its data's type with numba's ``overload``, as a target does the
# functions above, doing what its Python call does, bit for bit.


def tick_hook(hook: Any, t: float) -> bool:
    """The hook's call after the tick that ends at ``t`` [s] (False: a read it needs failed)."""
    raise NotImplementedError("compiled only: a hook implements it with numba's overload")


def tick_hook_ready(hook: Any) -> bool:
    """Whether :func:`tick_hook` can take the next tick (False: the Python path first)."""
    raise NotImplementedError("compiled only: a hook implements it with numba's overload")


class Target(abc.ABC):
    """A robot behind the command layer. See the module docstring for the contract."""

    #: control period the target expects commands at [s]
    dt: float

    @abc.abstractmethod
    def enable(self) -> None:
        """Power the motors and start accepting commands. Raises TargetError on failure."""

    @abc.abstractmethod
    def disable(self) -> None:
        """Stop the motors (limp or braked, as the hardware does). Safe in any state."""

    @abc.abstractmethod
    def read_state(self) -> JointState:
        """Latest joint feedback (non-blocking); ``timestamp`` tells its age."""

    @abc.abstractmethod
    def write(self, command: JointCommand) -> None:
        """Send one command (called by the safety guard only, once per control tick)."""

    @abc.abstractmethod
    def now(self) -> float:
        """The target's clock [s], the time base of state timestamps."""

    def faults(self) -> tuple[str, ...]:
        """Current fault conditions; empty when healthy."""
        return ()

    def stream(self) -> Any:
        """The data of the compiled per-tick I/O (:func:`stream_read`, :func:`stream_write`,
        :func:`stream_now`) while the target offers it, else None (the default: every tick
        goes through the methods above). Callers pass it to compiled code at every action and
        every policy period: a :class:`~anthro_stack.bundle.Bundle` dispatches in ~1 µs
        whatever it holds."""
        return None

    def wants_commands_ahead(self) -> bool:
        """Whether the guard hands :meth:`before_stream` a compiled stream's commands first."""
        return False

    def before_stream(self, commands: Any) -> None:  # noqa: B027  (most targets need none)
        """Called by the guard before a compiled stream where :meth:`wants_commands_ahead`:
        the commands (k x 3 x n: position, velocity, acceleration) its plain ticks will write,
        as far as the guard's limiter alone decides (the feedback may stop the stream sooner),
        for per-command work the compiled write cannot do itself."""

    def after_stream(self) -> None:  # noqa: B027  (nothing to do for most targets)
        """Called by the guard after a compiled stream of one or more ticks: what the target's
        :meth:`write` does after a tick beyond the compiled I/O, for the stream's last tick
        (:func:`stream_ready` stops a stream at the first tick that needs it)."""

    def reset(self) -> None:  # noqa: B027  (a no-op is the right default for real hardware)
        """Prepare for a new episode (a simulated target whose world was rebuilt restarts
        disabled at t = 0); real targets keep their state and clock."""

    def close(self) -> None:
        """Disable and release resources."""
        self.disable()

    def __enter__(self) -> Target:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
