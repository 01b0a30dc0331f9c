"""One-off diagnostic (#13): 900 solve_ik answers (random starts, targets and hand-down
orientations; with and without the seed library; 0, 1 and 6 restarts) of the code in REPO,
saved to OUT.npy, to compare two commits' answers exactly (np.array_equal).
Usage: python ik_equal.py REPO OUT.npy"""

import sys

sys.path.insert(0, sys.argv[1])
import numpy as np
import anthro_stack

assert anthro_stack.__file__.startswith(sys.argv[1])
from anthro_stack.config import IKConfig
from anthro_stack.control.ik import ArmKinematics, solve_ik
from anthro_stack.robot import OrientationSpec, load_robot

kin = ArmKinematics(robot=load_robot())
rng = np.random.default_rng(5)
out = []
for lib in (True, False):
    for mr in (0, 1, 6):
        opt = IKConfig(backend="pinocchio", max_iterations=15, max_restarts=mr, seed_library=lib)
        for _ in range(150):
            q0 = kin.lower + (kin.upper - kin.lower) * rng.random(7)
            p = rng.uniform([0.1, -0.5, -0.1], [0.7, 0.4, 0.6])
            basis = load_robot().orientation.basis
            R = OrientationSpec(basis, rng.uniform(-0.5, 0.8), rng.uniform(-1, 1)).rotation()
            r = solve_ik(kin, q0, p, R, opt)
            out.append(
                np.r_[
                    r.q,
                    r.position_error,
                    r.orientation_error,
                    r.iterations,
                    list(type(r.status)).index(r.status),
                ]
            )
np.save(sys.argv[2], np.array(out))
print(len(out))
