"""Training runs from presets: one run (``anthro-stack train``) or a sweep of configs x seeds
on Ray (``anthro-stack sweep``).

A sweep hands each (config, seed) trial to Ray as a task that needs one CPU. Each trial is an
ordinary run folder ``<out>/<config stem>_s<seed>`` (the layout ``plot curves`` groups by), so
a trial can be inspected, packaged or resumed like any run. Ray retries a task whose worker
process dies (:attr:`SweepCluster.max_retries`); the retried trial resumes from its last
committed epoch (the trainer's epoch commit is atomic, so no epoch is lost or written twice).
Every start of a trial is appended to ``<trial>/attempts.log``, with the process's niceness.

A trial runs at the sweep's own scheduling priority plus :attr:`SweepCluster.niceness`
(default 0: like ``anthro-stack train``). Ray would otherwise start its workers 15 nicer than
the driver, so a trial yields its core to anything else on the machine (measured in
docs/training.md: a ``push_paper`` trial at Ray's default slowed from ~80 s an epoch to up to
280 s beside other work).

By default the sweep starts a private local Ray instance (``address="local"``) with one CPU
per core of this machine and never contacts another address; :attr:`SweepCluster.address`
submits to an existing cluster, whose nodes must all see ``out`` and the datasets at the same
paths (shared storage) and have this package installed.
"""

from __future__ import annotations

import csv
import dataclasses
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from anthro_stack.rl.config import TrainConfig, load_train_config


def train_run(
    cfg: TrainConfig,
    seed: int,
    out: Path,
    datasets: Path,
    resume: bool = False,
    progress: bool = True,
) -> list[dict[str, float]]:
    """One training run of ``cfg`` into ``out`` (expert data from ``datasets`` if the preset
    uses them); returns the progress rows written by this call."""
    from anthro_stack.envs import ENV_IDS, make
    from anthro_stack.envs.dataset import DatasetKey, load_expert_episodes
    from anthro_stack.randomization import load_profile
    from anthro_stack.rl.train import Demonstrations, train

    load_profile(cfg.randomization.profile)  # a bad profile fails here, not in a worker
    demos = None
    if cfg.demo.mode != "none":
        key = DatasetKey(cfg.task, cfg.command_state, cfg.demo.recorded_profile, cfg.robot)
        e = load_expert_episodes(key, Path(datasets))
        demos = Demonstrations(e.observation, e.achieved_goal, e.desired_goal, e.action)
    out = Path(out)
    if out.exists() and (out / "checkpoint.pt").exists() and not resume:
        raise ValueError(f"{out} already holds a run; pass --resume to continue it")
    make_env = partial(make, ENV_IDS[cfg.task], **cfg.env_kwargs())
    return train(cfg, make_env, out, seed, demos, resume=resume, progress=progress)


def with_overrides(
    cfg: TrainConfig,
    epochs: int | None = None,
    collector: str | None = None,
    precision: str | None = None,
    workers: int | None = None,
    rollout_workers: int | None = None,
    ray_address: str | None = None,
    robot: str | None = None,
) -> TrainConfig:
    """``cfg`` with the command line's overrides (None: the preset's value): ``loop.epochs``,
    ``loop.collector``, ``ddpg.precision``, ``loop.workers``, ``loop.rollout_workers``
    (with the ``"ray"`` collector), ``loop.ray_address`` and ``robot``."""
    if robot is not None:
        cfg = dataclasses.replace(cfg, robot=robot)
    if epochs is not None:
        cfg = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, epochs=epochs))
    if collector is not None:
        cfg = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, collector=collector))
    if precision is not None:
        cfg = dataclasses.replace(cfg, ddpg=dataclasses.replace(cfg.ddpg, precision=precision))
    if workers is not None:
        cfg = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, workers=workers))
    if rollout_workers is not None:
        # the workers as Ray actors, unless the command line chose another collector
        where = collector if collector is not None else "ray"
        loop = dataclasses.replace(cfg.loop, rollout_workers=rollout_workers, collector=where)
        cfg = dataclasses.replace(cfg, loop=loop)
    if ray_address is not None:
        cfg = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, ray_address=ray_address))
    return cfg


@dataclass(frozen=True)
class Trial:
    """One (config, seed) of a sweep."""

    config: Path
    seed: int
    folder: Path

    @property
    def name(self) -> str:
        return self.folder.name


@dataclass(frozen=True)
class SweepCluster:
    """Where and how a sweep's trials run on Ray (module docstring).

    Attributes:
        address: an existing Ray cluster to submit to; None starts a private local instance.
        num_cpus: the local instance's CPUs (None: one per core of this machine).
        max_concurrent: at most this many trials at once (None: all of them).
        max_retries: Ray's retries of a trial whose worker process dies.
        poll_s: the longest wait for a trial to finish between progress reports [s].
        niceness: added to the sweep's own priority for every trial (0-19).
    """

    address: str | None = None
    num_cpus: int | None = None
    max_concurrent: int | None = None
    max_retries: int = 3
    poll_s: float = 5.0
    niceness: int = 0


def parse_seeds(text: str) -> list[int]:
    """``"0-2"`` -> [0, 1, 2]; ``"0,3,5"`` -> [0, 3, 5]; ``"0-1,4"`` -> [0, 1, 4]."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        lo, sep, hi = part.partition("-")
        try:
            r = range(int(lo), int(hi) + 1) if sep else range(int(part), int(part) + 1)
        except ValueError:
            raise ValueError(f"--seeds {text!r}: expected e.g. 0-2 or 0,3,5") from None
        if not r:
            raise ValueError(f"--seeds {text!r}: empty range {part!r}")
        seeds.extend(r)
    if len(set(seeds)) != len(seeds) or any(s < 0 for s in seeds):
        raise ValueError(f"--seeds {text!r}: seeds must be distinct and >= 0")
    return seeds


def plan_trials(configs: Sequence[Path], seeds: Sequence[int], out: Path) -> list[Trial]:
    stems = [Path(c).stem for c in configs]
    if len(set(stems)) != len(stems):
        raise ValueError(f"two --config files share a name: {stems}")
    return [Trial(Path(c), s, Path(out) / f"{Path(c).stem}_s{s}") for c in configs for s in seeds]


def run_trial(
    config: str, seed: int, folder: str, epochs: int | None, datasets: str
) -> dict[str, float]:
    """The body of one trial (a Ray task): train, or resume after a lost attempt."""
    import torch

    torch.set_num_threads(1)
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    resume = (out / "checkpoint.pt").is_file()
    with open(out / "attempts.log", "a") as f:
        what = "resume" if resume else "start"
        f.write(f"{time.time():.3f} pid {os.getpid()} {what} nice {os.nice(0)}\n")
    cfg = with_overrides(load_train_config(Path(config)), epochs=epochs)
    train_run(cfg, seed, out, Path(datasets), resume=resume, progress=False)
    rows = read_rows(out)
    return {"epochs": len(rows), "success_rate": rows[-1]["success_rate"] if rows else -1.0}


def read_rows(folder: Path) -> list[dict[str, float]]:
    path = Path(folder) / "progress.csv"
    if not path.is_file():
        return []
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def sweep(
    configs: Sequence[Path],
    seeds: Sequence[int],
    out: Path,
    epochs: int | None = None,
    datasets: Path = Path("datasets"),
    cluster: SweepCluster = SweepCluster(),
    report: Callable[[str], None] = print,
) -> dict[str, dict[str, float]]:
    """Run every (config, seed) as a Ray task of one CPU on ``cluster`` (module docstring);
    returns each trial's last epoch count and success rate by trial name."""
    niceness = cluster.niceness
    if not 0 <= niceness <= 19:
        raise ValueError(f"niceness must be in [0, 19], got {niceness}")
    import ray

    for c in configs:
        load_train_config(Path(c))  # refuse a bad preset before anything starts
    trials = plan_trials(configs, seeds, out)
    Path(out).mkdir(parents=True, exist_ok=True)
    if cluster.address is None:
        ray.init(address="local", num_cpus=cluster.num_cpus or os.cpu_count() or 1,
                 include_dashboard=False, log_to_driver=False)  # fmt: skip
    else:
        ray.init(address=cluster.address, log_to_driver=False)
    try:
        # Ray's workers start RAY_worker_niceness (default 15) nicer than its raylet
        env = {"env_vars": {"RAY_worker_niceness": str(niceness)}}
        task = ray.remote(num_cpus=1, max_retries=cluster.max_retries, runtime_env=env)(run_trial)
        limit = cluster.max_concurrent or len(trials)
        pending = list(trials)
        running: dict[ray.ObjectRef, Trial] = {}
        results: dict[str, dict[str, float]] = {}
        seen: dict[str, int] = {}
        failed: dict[str, str] = {}
        report(f"sweep: {len(trials)} trials into {out} (at most {limit} at once)")
        while pending or running:
            while pending and len(running) < limit:
                t = pending.pop(0)
                ref = task.remote(str(t.config), t.seed, str(t.folder), epochs, str(datasets))
                running[ref] = t
            done, _ = ray.wait(list(running), num_returns=1, timeout=cluster.poll_s)
            for t in running.values():  # progress per trial while it runs
                rows = read_rows(t.folder)
                if rows and len(rows) != seen.get(t.name):
                    seen[t.name] = len(rows)
                    r = rows[-1]
                    report(f"  {t.name}: epoch {int(r['epoch'])}, success {r['success_rate']:.2f}")
            for ref in done:
                t = running.pop(ref)
                try:
                    results[t.name] = ray.get(ref)
                except ray.exceptions.RayError as exc:  # failed after all its retries
                    failed[t.name] = str(exc).splitlines()[0]
                    report(f"  {t.name}: FAILED: {failed[t.name]}")
                    continue
                report(
                    f"  {t.name}: done, {int(results[t.name]['epochs'])} epochs, last success "
                    f"{results[t.name]['success_rate']:.2f}"
                )
        if failed:
            raise RuntimeError(f"{len(failed)} trial(s) failed: {', '.join(sorted(failed))}")
        return results
    finally:
        ray.shutdown()
