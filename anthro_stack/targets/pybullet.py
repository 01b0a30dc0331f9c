"""The PyBullet target: the arm of a :class:`anthro_stack.sim.Scene` under joint position control.

Each :meth:`write` sets the position targets (with the command's velocity as feed-forward,
forces limited by the URDF efforts, speeds capped at the URDF velocity limits) and advances the
physics by one control period. Outside ``sim``, this is the only module that moves the
simulated arm.
"""

from __future__ import annotations

from anthro_stack.sim import Scene
from anthro_stack.targets.base import Target, TargetError
from anthro_stack.types import JointCommand, JointState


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
        position_gain: float = 0.1,
        velocity_gain: float = 1.0,
    ) -> None:
        if physics_steps_per_tick < 1:
            raise ValueError(f"physics_steps_per_tick must be >= 1, got {physics_steps_per_tick}")
        self.scene = scene
        self.steps = physics_steps_per_tick
        self.dt = scene.config.time_step * physics_steps_per_tick
        self.position_gain = position_gain
        self.velocity_gain = velocity_gain
        self.t = 0.0
        self.enabled = False
        #: if a list, every written command is appended (for plots of the written stream)
        self.log: list[JointCommand] | None = None

    def reset(self) -> None:
        """After the scene was rebuilt (a new episode): the arm starts limp, the clock at 0."""
        self.enabled = False
        self.t = 0.0

    def enable(self) -> None:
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
        return JointState(q, v, self.t)

    def write(self, command: JointCommand) -> None:
        if not self.enabled:
            raise TargetError("PyBulletTarget.write while disabled; call enable() first")
        if self.log is not None:
            self.log.append(command)
        self.scene.set_position_targets(
            command.position, self.position_gain, self.velocity_gain, qd=command.velocity
        )
        for _ in range(self.steps):
            self.scene.step()
        self.t += self.dt

    def now(self) -> float:
        return self.t
