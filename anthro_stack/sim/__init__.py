"""PyBullet scene of the arm on its table: the only package that imports pybullet."""

from anthro_stack.sim.pybullet_hooks import timed_physics
from anthro_stack.sim.scene import Scene
from anthro_stack.sim.scene_config import SceneConfig

__all__ = ["Scene", "SceneConfig", "timed_physics"]
