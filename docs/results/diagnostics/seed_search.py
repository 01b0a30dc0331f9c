"""One-off diagnostic (#13): the IK seed library's nearest-pose search, the grid
(``SeedLibrary.nearest``) against the linear scan it replaced (``_nearest_row``), on 500 poses of
random in-limit configurations moved by N(0, 4 cm) in position (the command layer's case: a
target between stored poses). Best of 5 passes, us per query. Usage: python seed_search.py"""

import time

import numpy as np

from anthro_stack.control.ik import ArmKinematics, _nearest_row
from anthro_stack.robot import load_robot

kin = ArmKinematics(robot=load_robot())
lib = kin.seed_library
rng = np.random.default_rng(0)
poses = []
for _ in range(500):
    R, p = kin.chain.forward(kin.lower + (kin.upper - kin.lower) * rng.random(7))
    poses.append((np.ascontiguousarray(R), p + rng.normal(0.0, 0.04, 3)))
for name, search in (
    ("grid", lambda R, p: lib.nearest(R, p)),
    ("linear scan", lambda R, p: _nearest_row(lib.features, R, p)),
):
    best = np.inf
    for _ in range(5):
        t = time.perf_counter()
        for R, p in poses:
            search(R, p)
        best = min(best, (time.perf_counter() - t) / len(poses))
    print(f"{name:12s} {best * 1e6:6.2f} us per query")
filled = np.count_nonzero(np.diff(lib.starts))
print(f"grid {lib.cells.tolist()} cells, {len(lib.order) / filled:.1f} rows per non-empty cell")
