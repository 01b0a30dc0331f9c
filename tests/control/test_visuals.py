"""The arm's visual shapes: the URDF's, placed by Pinocchio where PyBullet draws them."""

from __future__ import annotations

import numpy as np

from anthro_stack.control.visuals import ArmVisuals
from anthro_stack.sim import Scene
from tests.robots import HOME_ARM, ROBOT


def test_the_visual_shapes_sit_on_the_links_pinocchio_and_pybullet_place():
    view_q = np.array([*HOME_ARM, 0.03])
    scene = Scene(visuals=True)
    try:
        scene.reset_joints(view_q)
        visuals = ArmVisuals(ROBOT)
        ours = {s.name: p for s, (p, _) in zip(visuals.shapes, visuals.poses(view_q), strict=True)}
        c = scene.client
        # every shape's centre is where PyBullet draws one of the arm's visual shapes
        for name, p in ours.items():
            world = []
            for d in c.getVisualShapeData(scene.robot):
                link = d[1]
                if link == -1:
                    pos, orn = c.getBasePositionAndOrientation(scene.robot)
                else:
                    st = c.getLinkState(scene.robot, link)
                    pos, orn = st[4], st[5]
                world.append(np.array(c.multiplyTransforms(pos, orn, d[5], d[6])[0]))
            assert min(np.linalg.norm(w - p) for w in world) < 1e-4, name
        assert len(c.getVisualShapeData(scene.robot)) == len(ours)
    finally:
        scene.close()
