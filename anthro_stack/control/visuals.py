"""The arm's visual shapes from the URDF and their poses at a configuration (for the 3D view).

Pinocchio reads the URDF's ``<visual>`` elements (the one model PyBullet and the IK load too);
:meth:`ArmVisuals.poses` places every shape at a joint vector with Pinocchio's forward
kinematics. The shapes stay descriptions (a box's size, a cylinder's radius and length, a mesh
file and its scale); :mod:`anthro_stack.view.geometry` makes them meshes.

Units: m, rad (base frame); rotations as (w, x, y, z) quaternions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from anthro_stack.robot import RobotSpec, commanded_index


@dataclass(frozen=True)
class VisualShape:
    """One ``<visual>``: its name, kind (``box``, ``cylinder``, ``sphere`` or ``mesh``), size
    (box: its 3 edges; cylinder: radius, length; sphere: radius; mesh: its 3 scale factors),
    mesh file ("" unless a mesh) and RGBA colour (0-1)."""

    name: str
    kind: str
    size: tuple[float, ...]
    mesh_path: str
    rgba: tuple[float, float, float, float]


def _shape(obj: pin.GeometryObject) -> VisualShape:
    g = obj.geometry
    kind = type(g).__name__
    rgba = tuple(float(c) for c in obj.meshColor)
    if kind == "Box":
        size = tuple(2.0 * float(h) for h in g.halfSide)
    elif kind == "Cylinder":
        size = (float(g.radius), 2.0 * float(g.halfLength))
    elif kind == "Sphere":
        size = (float(g.radius),)
    elif obj.meshPath:
        return VisualShape(obj.name, "mesh", tuple(map(float, obj.meshScale)), obj.meshPath, rgba)  # type: ignore[arg-type]
    else:
        raise ValueError(f"visual {obj.name!r}: geometry {kind} is not a box, cylinder or mesh")
    return VisualShape(obj.name, kind.lower(), size, "", rgba)  # type: ignore[arg-type]


def _wxyz(rotation: np.ndarray) -> np.ndarray:
    q = pin.Quaternion(rotation)
    return np.array([q.w, q.x, q.y, q.z])


class ArmVisuals:
    """A robot's visual shapes (its URDF's) and their world poses at a vector of its commanded
    joints (:attr:`~anthro_stack.robot.RobotSpec.commanded`; a mimic finger follows its
    leader)."""

    def __init__(self, robot: RobotSpec) -> None:
        path = robot.urdf_path
        self.model, self.visual = pin.buildModelsFromUrdf(
            str(path), str(path.parent), geometry_types=pin.GeometryType.VISUAL
        )
        names = tuple(self.model.names[i] for i in range(1, self.model.njoints))
        self._source = commanded_index(robot, names)
        self.data = self.model.createData()
        self.visual_data = pin.GeometryData(self.visual)
        self.shapes = tuple(_shape(o) for o in self.visual.geometryObjects)

    def poses(self, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """(position, wxyz) of every shape at the commanded joints ``q``, in :attr:`shapes`
        order."""
        full = np.asarray(q, dtype=np.float64)[self._source]
        pin.forwardKinematics(self.model, self.data, full)
        pin.updateGeometryPlacements(self.model, self.data, self.visual, self.visual_data)
        return [(m.translation.copy(), _wxyz(m.rotation)) for m in self.visual_data.oMg]
