"""One-off diagnostic (#13): what the trajectory's Ruckig calls cost on their own, 8 joints
(best of 5 timeit repeats): OnlineTrajectory.step_position (the per-tick sample), preview
(the clearance step's offline plan, sampled every 25 ms to its end), and Ruckig's own
Trajectory.at_time and calculate. Usage: python ruckig_calls.py"""

import timeit

import numpy as np
from ruckig import InputParameter, Ruckig, Trajectory

from anthro_stack.control.trajectory import OnlineTrajectory

N = 8


def best_us(fn: object, number: int) -> float:
    return min(timeit.repeat(fn, number=number, repeat=5)) / number * 1e6  # type: ignore[arg-type]


def main() -> None:
    tr = OnlineTrajectory(1 / 240, np.full(N, 2.0), np.full(N, 10.0), np.full(N, 100.0))
    tr.reset(np.zeros(N))
    tr.set_target(np.full(N, 5.0))  # 2.5 s away at 2 rad/s: every sample below is on the way
    print(f"step_position {best_us(tr.step_position, 100):.2f} us")
    tr.reset(np.zeros(N))
    goal = np.full(N, 0.3)
    k = len(tr.preview(goal, 0.025))
    print(f"preview {best_us(lambda: tr.preview(goal, 0.025), 500):.1f} us ({k} samples)")
    otg, inp, traj = Ruckig(N), InputParameter(N), Trajectory(N)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [2.0] * N, [10.0] * N, [100.0] * N
    inp.current_position, inp.target_position = [0.0] * N, [0.3] * N
    otg.calculate(inp, traj)
    print(f"Trajectory.at_time {best_us(lambda: traj.at_time(0.1), 20000):.2f} us")
    print(f"Ruckig.calculate {best_us(lambda: otg.calculate(inp, traj), 2000):.2f} us")


if __name__ == "__main__":
    main()
