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

Units: rad, rad/s (arm), m, m/s (hand opening), s. Joint order: the robot's commanded joints
(``RobotSpec.commanded``).
Only :class:`anthro_stack.safety.guard.SafetyGuard` calls :meth:`write`.
"""

from __future__ import annotations

import abc

from anthro_stack.types import JointCommand, JointState

#: times on the control tick's grid compare within this [s]: an after-tick hook due at ``t``
#: acts at a tick that ends within it (a camera's frames, ``envs/object_sensor.py``)
TICK_TOLERANCE = 1e-9


class TargetError(RuntimeError):
    """A target could not do what was asked (enable, disable, send)."""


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
