"""One-off diagnostic (#13, session 18): an episode that depends on what its env ran before.
Runs the Pick-and-Place scripted expert on the seeds a second collection worker of two runs
before seed 642 (seeds >= 600 that are 2 or 3 mod 4), then seed 642, and prints the first
action row where its actions differ from seed 642 run first in a new env. MODE: ``as-is`` (the
reset in place), ``full`` (a full rebuild before 642: ``Scene.rebuild(full=True)``), ``robot``
(before 642, only the arm removed and loaded again, the table kept), or ``no-early-exit`` (both
envs with PyBullet's ``solverResidualThreshold`` 0: every step runs all solver iterations).
Usage: python reset_history.py REPO [MODE]"""

import inspect
import sys
import textwrap

sys.path.insert(0, sys.argv[1])

import numpy as np

import anthro_stack.sim.scene as scene_module
from anthro_stack.envs.dataset import DatasetKey, _make_expert, run_expert_episode

mode = sys.argv[2] if len(sys.argv) > 2 else "as-is"
SEED = 642


def actions_of(env, expert) -> np.ndarray:
    return np.array(run_expert_episode(env, expert, SEED)[1])


def make():
    env, expert = _make_expert(DatasetKey("pick_and_place"))
    if mode == "no-early-exit":
        env.unwrapped.scene.client.setPhysicsEngineParameter(solverResidualThreshold=0.0)
    return env, expert


env, expert = make()
alone = actions_of(env, expert)
env.close()

env, expert = make()
for seed in range(600, SEED):
    if seed % 4 in (2, 3):
        run_expert_episode(env, expert, seed)
scene = env.unwrapped.scene
if mode == "full":
    scene.rebuild(full=True)
elif mode == "robot":
    # the build without the table's lines, bound to this scene: the arm and the cube anew
    lines = textwrap.dedent(inspect.getsource(scene_module.Scene._build)).splitlines()
    start = next(i for i, ln in enumerate(lines) if "sx, sy = config.table_size" in ln)
    stop = next(i for i, ln in enumerate(lines) if "flags = p.URDF_USE_INERTIA_FROM_FILE" in ln)
    namespace = dict(vars(scene_module))
    exec("\n".join(lines[:start] + lines[stop:]), namespace)  # (a probe)
    robot = scene.robot
    for marker in reversed(scene._markers):
        scene.client.removeBody(marker)
    scene._markers.clear()
    scene.client.removeBody(scene.cube)
    scene.client.removeBody(scene.robot)
    namespace["_build"](scene)
    assert scene.robot == robot
after = actions_of(env, expert)
rows = np.flatnonzero(np.any(after != alone, axis=1))
print(mode, "the same actions" if rows.size == 0 else f"actions differ from row {rows[0]}")
