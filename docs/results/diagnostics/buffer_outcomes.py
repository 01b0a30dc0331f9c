"""One-off diagnostic (#15): what a run's replay buffer holds to learn from, per block of its
training episodes: the share of episodes that moved the cube at all (> 1 cm from where it
started), that lifted it (> 2 cm above its start height, Pick-and-Place), and that ended with
the cube at the episode's goal (within the tasks' success distance, ``TaskConfig``). Hindsight
relabelling can only turn an episode into a lesson about the cube if the cube moved in it.

Reads the run's ``buffer-*.npz`` (the ring buffer the checkpoint resumes from: at most
``[her] buffer_episodes`` episodes, oldest first after a wrap), ``progress.csv`` (for the
number of training episodes the run made) and ``config.json`` (a ``demo.mode = "init"`` run
put its ``demo.episodes`` demonstrations into the buffer first: their rows are labelled as
demonstrations, the run's own episodes from 0). Usage:
python buffer_outcomes.py RUN [EPISODES_PER_BLOCK (default 1000)]
"""

import csv
import json
import sys
from pathlib import Path

import numpy as np

from anthro_stack.envs.tasks.base import TaskConfig

MOVED_M, LIFTED_M = 0.01, 0.02
SUCCESS_M = TaskConfig().distance_threshold


def main() -> None:
    run = Path(sys.argv[1])
    block = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    (path,) = sorted(run.glob("buffer-*.npz"))[-1:]
    d = np.load(path)
    size, nxt = int(d["size"]), int(d["next"])
    steps = d["a"].shape[1]
    with open(run / "progress.csv") as f:
        made = int(float(list(csv.DictReader(f))[-1]["env_steps"])) // steps
    demo = json.loads((run / "config.json").read_text())["demo"]
    demos = int(demo["episodes"]) if demo["mode"] == "init" else 0
    # the buffer holds the last `size` episodes stored (the demonstrations first, then the
    # run's own); once it has wrapped, the oldest of them is at `next`
    stored = demos + made
    order = np.r_[nxt:size, 0:nxt] if stored > size else np.arange(size)
    ag, g = d["ag"][order], d["g"][order]
    first = max(stored - size, 0)  # the stored position of the buffer's oldest row
    start = ag[:, 0, :]
    moved = np.linalg.norm(ag - start[:, None, :], axis=2).max(axis=1) > MOVED_M
    lifted = (ag[:, :, 2] - start[:, None, 2]).max(axis=1) > LIFTED_M
    success = np.linalg.norm(ag[:, -1, :] - g[:, -1, :], axis=1) < SUCCESS_M
    goal_up = (g[:, 0, 2] - start[:, 2]) > LIFTED_M
    print(f"{path}: {size} episodes")
    print("episodes | moved > 1 cm | lifted > 2 cm | at the goal | goal above the table")
    for i in range(0, size, block):
        s = slice(i, min(i + block, size))
        n = s.stop - s.start
        a, b = first + s.start, first + s.stop - 1
        if b < demos:
            label = f"demonstrations {a}-{b}"
        elif a < demos:
            label = f"demonstrations {a}-{demos - 1} + own 0-{b - demos}"
        else:
            label = f"{a - demos}-{b - demos}"
        print(
            f"{label} | {moved[s].mean():.3f} | "
            f"{lifted[s].mean():.3f} | {success[s].mean():.3f} ({success[s].sum()}/{n}) | "
            f"{goal_up[s].mean():.2f}"
        )


if __name__ == "__main__":
    main()
