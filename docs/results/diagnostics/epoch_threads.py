"""One-off diagnostic (#13): the wall clock of one paper-faithful epoch (push_paper_no_expert:
100 training + 50 evaluation episodes, 40 gradient steps per 2 episodes) with the process
collector (one worker) and the learner on each given number of torch threads, as
``bench epoch`` times it. Usage: python epoch_threads.py REPO THREADS [THREADS ...]
(e.g. ``REPO 2 1``)."""

import dataclasses
import sys

sys.path.insert(0, sys.argv[1])

import torch

import anthro_stack
from anthro_stack.bench.train_throughput import timed_epoch
from anthro_stack.paths import data_dir
from anthro_stack.rl.config import load_train_config


def main() -> None:
    assert anthro_stack.__file__.startswith(sys.argv[1]), anthro_stack.__file__
    cfg = load_train_config(data_dir("controllers") / "training" / "push_paper_no_expert.toml")
    for threads in map(int, sys.argv[2:]):
        loop = dataclasses.replace(cfg.loop, collector="process", workers=1, threads=threads)
        torch.set_num_threads(threads)
        seconds = timed_epoch(dataclasses.replace(cfg, loop=loop))[0]
        print(f"learner on {threads} torch threads: epoch {seconds:.1f} s", flush=True)


if __name__ == "__main__":  # (the process collector spawns: its workers import this file)
    main()
