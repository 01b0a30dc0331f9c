"""The arm model as data: joint and frame names and limits, read from the URDF.

Nothing here imports a simulator or a kinematics library; ``sim`` and ``control`` build their own
models from :func:`anthro_stack.paths.urdf_path` and check them against this description.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from anthro_stack.paths import urdf_path

#: The seven arm joints, proximal to distal, then the hand's one DOF.
ARM_JOINTS = (
    "shoulder_flexion",
    "shoulder_abduction",
    "shoulder_rotation",
    "elbow_flexion",
    "forearm_rotation",
    "wrist_flexion",
    "wrist_deviation",
)
HAND_JOINT = "hand"
JOINTS = (*ARM_JOINTS, HAND_JOINT)
#: The point the policy controls (between the pads, 0.16 m below the wrist).
EE_FRAME = "ee"

#: Fixed start pose [rad] (paper: the arm starts in a fixed pose): the palm faces the table with the
#: grasp point about 0.15 m above it, in the middle of the task region, joints mid-range.
HOME_ARM = (0.0, 0.55, 0.0, 2.02, 0.86, 0.73, -0.30)


@dataclass(frozen=True)
class Joint:
    """One movable joint of the URDF. Units: rad and rad/s (revolute) or m and m/s (prismatic)."""

    name: str
    type: str
    axis: tuple[float, float, float]
    lower: float
    upper: float
    velocity: float
    effort: float


@dataclass(frozen=True)
class ArmModel:
    """Movable joints of the URDF, in chain order, plus the path they came from."""

    path: Path
    joints: tuple[Joint, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"no joint {name!r}; valid: {', '.join(self.names)}")

    def lower(self, names: tuple[str, ...] = ARM_JOINTS) -> np.ndarray:
        return np.array([self.joint(n).lower for n in names])

    def upper(self, names: tuple[str, ...] = ARM_JOINTS) -> np.ndarray:
        return np.array([self.joint(n).upper for n in names])

    def max_velocity(self, names: tuple[str, ...] = ARM_JOINTS) -> np.ndarray:
        return np.array([self.joint(n).velocity for n in names])


def _floats(text: str | None, n: int, what: str) -> tuple[float, ...]:
    values = tuple(float(v) for v in (text or "").split())
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{what}: expected {n} finite numbers, got {text!r}")
    return values


def parse_urdf(path: Path) -> ArmModel:
    """Read the movable joints of a URDF (revolute, prismatic) in file order."""
    root = ET.parse(path).getroot()
    joints = []
    for el in root.findall("joint"):
        jtype = el.get("type", "")
        if jtype not in ("revolute", "prismatic"):
            continue
        name = el.get("name", "")
        limit = el.find("limit")
        axis_el = el.find("axis")
        if limit is None:
            raise ValueError(f"{path}: joint {name!r} has no <limit>")
        axis = _floats(axis_el.get("xyz") if axis_el is not None else "1 0 0", 3, f"{name} axis")
        joints.append(
            Joint(
                name=name,
                type=jtype,
                axis=(axis[0], axis[1], axis[2]),
                lower=float(limit.get("lower", "nan")),
                upper=float(limit.get("upper", "nan")),
                velocity=float(limit.get("velocity", "nan")),
                effort=float(limit.get("effort", "nan")),
            )
        )
    return ArmModel(path=path, joints=tuple(joints))


@lru_cache(maxsize=1)
def load_arm_model() -> ArmModel:
    """The shipped arm model (cached; it is immutable)."""
    return parse_urdf(urdf_path())


def format_joint_table(model: ArmModel) -> str:
    """The joint table as fixed-width text (what ``anthro-stack model`` prints)."""
    header = (
        f"{'joint':<20}{'type':<11}{'axis':<14}{'lower':>9}{'upper':>9}"
        f"{'velocity':>10}{'effort':>8}"
    )
    lines = [f"model: {model.path}", header, "-" * len(header)]
    for j in model.joints:
        axis = " ".join(f"{a:+.0f}" for a in j.axis)
        lines.append(
            f"{j.name:<20}{j.type:<11}{axis:<14}{j.lower:>9.3f}{j.upper:>9.3f}"
            f"{j.velocity:>10.2f}{j.effort:>8.1f}"
        )
    lines.append("units: lower/upper in rad (revolute) or m (prismatic); velocity in rad/s or m/s;")
    lines.append("       effort in N*m or N")
    return "\n".join(lines)


def hand_down_rotation(pitch: float = 0.349066, yaw: float = 0.0) -> np.ndarray:
    """The manipulation orientation of ``ee`` in the base frame (a 3x3 rotation matrix).

    Palm facing the table, fingers pointing forward (+x) and tilted ``pitch`` [rad] below the
    horizontal, the pads closing along the base's y axis; ``yaw`` [rad] turns it about z.
    The default pitch (20 deg) is where the arm reaches the whole task region (see the model
    README).
    """
    # Columns: images of the palm's (width, normal, proximal) axes with pitch = yaw = 0.
    R0 = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return Rz @ Ry @ R0
