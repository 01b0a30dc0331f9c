"""One-off diagnostic (#13): how many samples the clearance step's plan check needs when it
checks the plan in passes (every s-th sample and the end first, then finer) and stops at the
first pass with a sample below its floor. 1000 uniform random actions on AnthroPush-v0
(seed 0); every checked plan's samples are judged one by one, then each pass order is replayed
on that record. Prints samples and path_clear calls per check, for each order.
Usage: python path_passes.py [REPO] (REPO: a worktree whose code to use, default this one)."""

import sys

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import gymnasium as gym
import numpy as np

import anthro_stack.envs  # noqa: F401
from anthro_stack.control import clearance
from anthro_stack.control.trajectory import OnlineTrajectory

path_clear = clearance.Clearance.path_clear
records: list[np.ndarray] = []


def preview_passes(self, position, step, stride):
    # one pass of every sample, so that each plan is recorded whole
    return iter([self.preview(position, step)])


def recorded(self, positions, start_height, keepout=None):
    bad = np.array(
        [
            not path_clear(self, positions[i : i + 1], start_height, keepout)
            for i in range(len(positions))
        ]
    )
    records.append(bad)
    return not bad.any()


OnlineTrajectory.preview_passes = preview_passes
clearance.Clearance.path_clear = recorded
env = gym.make("AnthroPush-v0")
env.reset(seed=0)
env.action_space.seed(0)
for _ in range(1000):
    _, _, term, trunc, _ = env.step(env.action_space.sample())
    if term or trunc:
        env.reset()


def replay(bad: np.ndarray, strides: list[int]) -> tuple[int, int]:
    done = np.zeros(bad.size, dtype=bool)
    samples = calls = 0
    for s in strides:
        idx = [i for i in range(s - 1, bad.size, s) if not done[i]]
        if not done[-1] and bad.size - 1 not in idx:
            idx.append(bad.size - 1)
        done[idx] = True
        samples, calls = samples + len(idx), calls + 1
        if bad[idx].any():
            break
    return samples, calls


crossing = [b for b in records if b.any()]
print(
    f"{len(records)} checked plans, {len(crossing)} ({len(crossing) / len(records):.0%}) cross a "
    f"floor; {np.mean([b.mean() for b in crossing]):.0%} of a crossing plan's samples are below it"
)
for strides in ([1], [4, 1], [8, 1], [8, 2, 1], [16, 4, 1]):
    r = np.array([replay(b, strides) for b in records])
    print(
        f"passes {strides}: {r[:, 0].mean():.1f} samples and {r[:, 1].mean():.2f} checks per plan"
    )
