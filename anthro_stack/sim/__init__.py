"""PyBullet scene of the arm on its table: the only package that imports pybullet."""

from anthro_stack.sim.scene import Scene, SceneConfig, timed_physics

__all__ = ["Scene", "SceneConfig", "timed_physics"]
