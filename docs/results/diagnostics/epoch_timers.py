"""One-off diagnostic (#13): where the learner's process spends a process-collector epoch of
push_paper_no_expert shortened to 40 training + 20 evaluation episodes (one warm-up episode in
each process first), with plain timers (no profiler): the updates, the wait for the worker's
episodes, the submits, the stores and the evaluation, in s.
Usage: python epoch_timers.py"""

import dataclasses, tempfile, time
from functools import partial
from pathlib import Path
import torch
import anthro_stack
from anthro_stack.envs import make
from anthro_stack.paths import data_dir
from anthro_stack.rl.config import load_train_config
from anthro_stack.rl.collector import EpisodeJob, run_episode, ProcessCollector
from anthro_stack.rl import train as T


def main():
    torch.set_num_threads(1)
    spent = {}

    def timed(owner, name, key):
        f = getattr(owner, name)

        def w(*a, **k):
            t = time.perf_counter()
            r = f(*a, **k)
            spent[key] = spent.get(key, 0.0) + time.perf_counter() - t
            return r

        setattr(owner, name, w)

    timed(T.Trainer, "_update", "update")
    timed(ProcessCollector, "collect", "collect wait")
    timed(ProcessCollector, "submit", "submit")
    timed(T.Trainer, "_store", "store")
    timed(T.Trainer, "evaluate", "evaluate")
    cfg = load_train_config(data_dir("controllers") / "training" / "push_paper_no_expert.toml")
    cfg = dataclasses.replace(
        cfg,
        loop=dataclasses.replace(
            cfg.loop, collector="process", episodes_per_epoch=40, eval_episodes=20
        ),
    )
    with tempfile.TemporaryDirectory() as d:
        tr = T.Trainer(cfg, partial(make, "AnthroPush-v0"), Path(d), seed=0)
        w = EpisodeJob(0, 0.5, False)
        tr.collector.submit(tr.agent.acting_policy(), [w])
        run_episode(tr.env, tr.agent.acting_policy(), w, cfg, 0)
        tr.collector.collect()
        spent.clear()
        t = time.perf_counter()
        tr.run_epoch()
        print(
            "epoch s", round(time.perf_counter() - t, 2), {k: round(v, 2) for k, v in spent.items()}
        )
        tr.close()


if __name__ == "__main__":
    main()
