"""The arm's visual shapes as meshes (:mod:`trimesh`) in their own frames: boxes, cylinders and
spheres built from the URDF's sizes, mesh files loaded with their scale. Their poses come from
:class:`~anthro_stack.control.visuals.ArmVisuals`."""

from __future__ import annotations

import numpy as np
import trimesh

from anthro_stack.control.visuals import VisualShape


def shape_mesh(shape: VisualShape) -> trimesh.Trimesh:
    """``shape`` as a triangle mesh in its own frame [m]."""
    if shape.kind == "box":
        return trimesh.creation.box(extents=shape.size)
    if shape.kind == "cylinder":
        radius, length = shape.size
        return trimesh.creation.cylinder(radius=radius, height=length, sections=24)
    if shape.kind == "sphere":
        return trimesh.creation.icosphere(radius=shape.size[0])
    mesh: trimesh.Trimesh = trimesh.load(shape.mesh_path, force="mesh")  # type: ignore[assignment]
    mesh.apply_scale(np.asarray(shape.size))
    return mesh


def rgb(shape: VisualShape) -> tuple[int, int, int]:
    """The shape's colour as 0-255 RGB."""
    r, g, b, _ = shape.rgba
    return round(255 * r), round(255 * g), round(255 * b)
