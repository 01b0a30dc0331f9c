"""Targets: what the safety guard writes joint commands to (PyBullet, CAN, kinematic)."""

from anthro_stack.targets.base import Target, TargetError

__all__ = ["Target", "TargetError"]
