"""The scene's constants (:class:`SceneConfig`): physics step, table, cube, hand holding force
and how the URDF is loaded (:class:`anthro_stack.sim.scene.Scene` builds from them; a
randomization profile perturbs them per episode). Units: m, s, kg, N.
"""

from __future__ import annotations

from dataclasses import dataclass

from anthro_stack.config import check_ranges, ranged


@dataclass(frozen=True)
class SceneConfig:
    """Scene constants.

    Attributes:
        time_step: physics step [s] (paper: 1/240).
        table_size: table top extent (x, y) [m]; its rear edge is at x = ``table_x_min``.
        table_x_min: x of the table's rear edge [m] (the pedestal stands at x = -0.06 .. 0.08).
        cube_size: edge of the manipulated cube [m].
        cube_mass: its mass [kg] (0.1 kg: a 5 cm cube of light wood).
        cube_friction: its lateral friction coefficient [1].
        cube_spinning_friction, cube_rolling_friction: its torsional and rolling friction
            coefficients [m] (Bullet's: the torque a contact point resists, about the normal
            and about the two tangents, per newton of normal force; combined with the other
            body's lateral friction). 0: a cube resting on a face touches the table at its
            four corners, whose lateral friction already resists its turning (at 3.5 cm from
            its centre) and whose spread resists its tipping. Above zero each of the cube's
            contact points gets three more solver rows (one for spinning, two for rolling;
            PyBullet's profile: 12 a sub-step for the four points on the table), which cost
            an eighth of an env step; at 0.001 / 0.0001 the shipped policies and the
            scripted experts succeed as they do at 0 (docs/environments.md).
        table_friction: the table's lateral friction coefficient [1].
        table_height: z of the table top in the base frame [m]: 0 where the robot believes
            it is; a randomization profile moves it (``dynamics.table_height_offset``).
        hand_holding_force: the force a pad at rest holds against [N]. The hand is a lead-screw
            slider: its drive pushes with 30 N (the URDF effort), but the screw cannot be
            backdriven, so the pad holds far larger loads. PyBullet's motor has one symmetric
            force cap, so the hand's cap follows the screw's state
            (:meth:`~anthro_stack.sim.scene.Scene.set_position_targets`): this holding force
            while the pad is at the nut or pushed back from it, the drive's 30 N while the nut
            presses it onto the cube (the grasp squeezes with 30 N, as before). With 30 N
            throughout, the cube knocked the closed pads open at 13.5x their speed limit
            (contact forces of 90-100 N; ``anthro-stack bench contact-audit``). The holding
            force as the cap in every state held them too (100 N and above), but the grasp
            then squeezed with it, and the scripted pick-and-place expert lost the cube in 10
            of 1010 episodes at 150 N (2 of those 10 seeds at 100 N, 0 at 30 or 60 N).
        merge_fixed_links: load the URDF with its fixed links merged into their parents
            (PyBullet's ``URDF_MERGE_FIXED_LINKS``). Same rigid bodies and shapes, 8 links
            instead of 13, so a physics step is cheaper. The merged frames (``ee``, the
            tips, the pads) then exist only in the kinematics (:mod:`anthro_stack.control`),
            which is where the env reads the hand's state from anyway. False keeps them as
            PyBullet links, e.g. to compare PyBullet's kinematics with Pinocchio's.
    """

    time_step: float = ranged(1.0 / 240.0, 0.0, 0.05, lo_open=True)
    table_size: tuple[float, float] = ranged((0.80, 1.00), 0.1, 5.0, n=2)
    table_x_min: float = ranged(-0.15, -2.0, 2.0)
    cube_size: float = ranged(0.05, 0.01, 0.1)
    cube_mass: float = ranged(0.1, 0.0, 10.0, lo_open=True)
    cube_friction: float = ranged(0.6, 0.0, 10.0)
    cube_spinning_friction: float = ranged(0.0, 0.0, 0.1)
    cube_rolling_friction: float = ranged(0.0, 0.0, 0.1)
    table_friction: float = ranged(0.5, 0.0, 10.0)
    table_height: float = ranged(0.0, -0.1, 0.1)
    hand_holding_force: float = ranged(150.0, 1.0, 1e4)
    merge_fixed_links: bool = True

    def __post_init__(self) -> None:
        check_ranges(self, "SceneConfig")
