"""PyBullet scene of the arm on its table: the only package that imports pybullet."""

from anthro_stack.sim.scene import Scene, SceneConfig

__all__ = ["Scene", "SceneConfig"]
