"""One-off diagnostic (#13): where the learner's process spends a process-collector epoch of
push_paper_no_expert, shortened to 30 training + 10 evaluation episodes (one warm-up episode
in each process first), under cProfile, sorted by cumulative time: the update against the wait
for the worker's episodes (collect).
Usage: python epoch_profile.py"""

import cProfile, pstats, dataclasses, tempfile, time
from functools import partial
from pathlib import Path
import torch

torch.set_num_threads(1)
import anthro_stack
from anthro_stack.envs import make
from anthro_stack.paths import data_dir
from anthro_stack.rl.config import load_train_config
from anthro_stack.rl.collector import EpisodeJob, run_episode
from anthro_stack.rl.train import Trainer


def main():
    cfg = load_train_config(data_dir("controllers") / "training" / "push_paper_no_expert.toml")
    loop = dataclasses.replace(
        cfg.loop, collector="process", episodes_per_epoch=30, eval_episodes=10
    )
    cfg = dataclasses.replace(cfg, loop=loop)
    with tempfile.TemporaryDirectory() as d:
        tr = Trainer(cfg, partial(make, "AnthroPush-v0"), Path(d), seed=0)
        w = EpisodeJob(0, 0.5, False)
        tr.collector.submit(tr.agent.acting_policy(), [w])
        run_episode(tr.env, tr.agent.acting_policy(), w, cfg, 0)
        tr.collector.collect()
        pr = cProfile.Profile()
        t = time.perf_counter()
        pr.enable()
        tr.run_epoch()
        pr.disable()
        print("epoch s", time.perf_counter() - t)
        tr.close()
    st = pstats.Stats(pr)
    st.sort_stats("cumtime").print_stats(25)


if __name__ == "__main__":
    main()
