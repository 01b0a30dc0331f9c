"""Episode collection, in this process or in a second one that runs while the learner updates.

An episode is fully determined by its reset seed, its clip limit, whether it explores, and the
acting policy's weights and normalizer statistics: exploration noise comes from a generator
seeded with the episode's own seed, so where an episode runs does not change what it records.

Episodes are run by a :class:`~anthro_stack.rl.policy.GoalPolicy` - the acting half of an
agent; this module never sees a learner. :class:`ProcessCollector` keeps worker processes (one
by default), each with its own env. The trainer hands them a snapshot of the acting policy and
a list of episodes, does its gradient steps meanwhile, and then takes the episodes back - the
other core steps the simulator while this one runs torch. A worker holds no state beyond the
last snapshot, so a checkpoint taken between epochs is complete and a resumed run continues
exactly.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from anthro_stack.config import DEFAULT_ACTION_MODE
from anthro_stack.rl.config import TrainConfig
from anthro_stack.rl.policy import GoalPolicy

Episode = dict[str, np.ndarray]


@dataclass(frozen=True)
class EpisodeJob:
    """One episode to run: reset seed, clip limit [m per step], exploration on or off, and how
    the limit acts on actions (``"scale"`` or ``"clip"``, :class:`~anthro_stack.config.
    ClipSchedule`)."""

    seed: int
    clip_limit: float
    explore: bool
    action_mode: str = DEFAULT_ACTION_MODE


def exploration_rng(run_seed: int, episode_seed: int) -> np.random.Generator:
    """The exploration noise generator of one episode (independent of where it runs)."""
    return np.random.default_rng([run_seed, episode_seed])


def run_episode(
    env: gym.Env,
    policy: GoalPolicy,
    job: EpisodeJob,
    cfg: TrainConfig,
    run_seed: int,
) -> tuple[Episode, bool]:
    """One episode; Gaussian noise and random actions if ``job.explore``, else deterministic.
    Returns the episode arrays (o, ag: T+1 rows; g, a: T rows) and its final success flag."""
    rng = exploration_rng(run_seed, job.seed) if job.explore else None
    options: dict[str, Any] = {"clip_limit": job.clip_limit}
    if job.action_mode != "scale":
        options["action_mode"] = job.action_mode
    obs, _ = env.reset(seed=job.seed, options=options)
    o, ag, g, acts = [obs["observation"]], [obs["achieved_goal"]], [], []
    done, success = False, False
    # the action's bound, in the executed action's units: the clip limit [m] in clip mode
    # (the policy's output is the motion itself), 1 in scale mode (the env scales by the limit);
    # noise and random actions are drawn relative to it, as HER draws them relative to max_u
    bound = job.clip_limit if job.action_mode == "clip" else 1.0
    while not done:
        a = policy.act(obs["observation"], obs["desired_goal"])
        if rng is not None:
            noise = cfg.exploration.noise_std * bound * rng.standard_normal(a.shape)
            a = np.clip(a + noise, -bound, bound)
            if rng.random() < cfg.exploration.random_prob:
                a = rng.uniform(-bound, bound, a.shape)
        # stored as executed: in clip mode the motion [m], which keeps its meaning when the
        # limit changes (the acting policy's own output is already inside the bound)
        a = np.clip(a, -bound, bound)
        g.append(obs["desired_goal"])
        obs, _, term, trunc, info = env.step(a.astype(np.float32))
        o.append(obs["observation"])
        ag.append(obs["achieved_goal"])
        acts.append(a)
        done = term or trunc
        success = bool(info["is_success"])
    ep = {"o": np.array(o), "ag": np.array(ag), "g": np.array(g), "a": np.array(acts)}
    return ep, success


def shares(jobs: list[EpisodeJob], n: int) -> list[list[EpisodeJob]]:
    """``jobs`` in ``n`` contiguous shares, in order (a worker each; the first are the
    smaller ones)."""
    return [jobs[w * len(jobs) // n : (w + 1) * len(jobs) // n] for w in range(n)]


def _worker(conn: Any, make_env: Callable[[], gym.Env], cfg: TrainConfig, run_seed: int) -> None:
    torch.set_num_threads(1)
    env = make_env()
    try:
        while True:
            msg = conn.recv()
            if msg is None:
                break
            policy, jobs = msg  # a GoalPolicy snapshot
            conn.send([run_episode(env, policy, job, cfg, run_seed) for job in jobs])
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        env.close()


class ProcessCollector:
    """Worker processes running episodes (see the module docstring): a batch is split into
    ``workers`` contiguous shares, one per worker, and collected back in job order.

    ``make_env`` must be picklable (e.g. ``functools.partial(anthro_stack.envs.make, id)``):
    the workers are started with the ``spawn`` method, which is safe with torch and PyBullet.
    """

    def __init__(
        self,
        make_env: Callable[[], gym.Env],
        cfg: TrainConfig,
        run_seed: int,
        timeout: float,
        workers: int = 1,
    ) -> None:
        if workers < 1:
            raise ValueError(f"ProcessCollector workers={workers}; valid: >= 1")
        ctx = mp.get_context("spawn")
        self.timeout = timeout
        self.conns: list[Any] = []
        self.processes: list[Any] = []
        for _ in range(workers):
            conn, child = ctx.Pipe()
            process = ctx.Process(
                target=_worker, args=(child, make_env, cfg, run_seed), daemon=True
            )
            process.start()
            child.close()
            self.conns.append(conn)
            self.processes.append(process)
        #: the workers that hold a submitted share (in job order)
        self._busy: list[int] = []

    @property
    def busy(self) -> bool:
        return bool(self._busy)

    def submit(self, policy: GoalPolicy, jobs: list[EpisodeJob]) -> None:
        """Start ``jobs`` in the workers with a snapshot of ``policy`` (returns at once)."""
        if self.busy:
            raise RuntimeError("ProcessCollector.submit while a batch is still running")
        snapshot = policy.snapshot()
        for w, share in enumerate(shares(jobs, len(self.conns))):
            if share or w == 0:  # (an empty batch still makes a round trip to one worker)
                self.conns[w].send((snapshot, share))
                self._busy.append(w)

    def collect(self) -> list[tuple[Episode, bool]]:
        """Wait for the submitted jobs; raises if a worker died or exceeds the timeout."""
        if not self.busy:
            raise RuntimeError("ProcessCollector.collect without a submitted batch")
        result: list[tuple[Episode, bool]] = []
        for w in self._busy:
            conn, process = self.conns[w], self.processes[w]
            if not conn.poll(self.timeout):
                alive = process.is_alive()
                self.close()
                raise RuntimeError(
                    f"episode worker {w} {'timed out' if alive else 'died'} "
                    f"(exit code {process.exitcode}) after {self.timeout:.0f} s"
                )
            result += conn.recv()
        self._busy = []
        return result

    def close(self) -> None:
        for conn, process in zip(self.conns, self.processes, strict=True):
            if process.is_alive():
                try:
                    conn.send(None)
                except (BrokenPipeError, OSError):
                    pass
        for conn, process in zip(self.conns, self.processes, strict=True):
            process.join(timeout=10)
            if process.is_alive():
                process.terminate()
                process.join(timeout=5)
            conn.close()
        self._busy = []


class _Rollout:
    """A Ray actor's state: one env; runs the episodes it is handed with the policy snapshot
    that comes with them."""

    def __init__(self, make_env: Callable[[], gym.Env], cfg: TrainConfig, run_seed: int) -> None:
        torch.set_num_threads(1)
        self.env, self.cfg, self.run_seed = make_env(), cfg, run_seed

    def run(self, policy: GoalPolicy, jobs: list[EpisodeJob]) -> list[tuple[Episode, bool]]:
        return [run_episode(self.env, policy, job, self.cfg, self.run_seed) for job in jobs]


class RayCollector:
    """``cfg.loop.rollout_workers`` Ray actors running episodes: a batch is split into one
    contiguous share per actor and collected back in job order (the interface of
    :class:`ProcessCollector`). Ray starts here if it is not running, on
    ``cfg.loop.ray_address`` or as a private local instance with one logical CPU per actor,
    and then stops with :meth:`close`; a Ray the caller started is used as it is (it must have
    a CPU per actor).
    """

    def __init__(self, make_env: Callable[[], gym.Env], cfg: TrainConfig, run_seed: int) -> None:
        import ray

        n = cfg.loop.rollout_workers
        #: whether this collector started Ray (and so shuts it down on close)
        self._owns_ray = not ray.is_initialized()
        if self._owns_ray:
            if cfg.loop.ray_address:
                ray.init(address=cfg.loop.ray_address, log_to_driver=False)
            else:
                ray.init(address="local", num_cpus=n, include_dashboard=False, log_to_driver=False)
        actor = ray.remote(num_cpus=1)(_Rollout)
        self._ray = ray
        self.timeout = cfg.loop.worker_timeout
        #: the actors' handles (untyped: Ray's stubs type a remote class's methods as plain)
        self.actors: list[Any] = [actor.remote(make_env, cfg, run_seed) for _ in range(n)]
        self._pending: list[Any] = []

    @property
    def busy(self) -> bool:
        return bool(self._pending)

    def submit(self, policy: GoalPolicy, jobs: list[EpisodeJob]) -> None:
        """Start ``jobs`` on the actors with a snapshot of ``policy`` (returns at once)."""
        if self.busy:
            raise RuntimeError("RayCollector.submit while a batch is still running")
        snapshot = self._ray.put(policy.snapshot())
        for actor, share in zip(self.actors, shares(jobs, len(self.actors)), strict=True):
            if share:
                self._pending.append(actor.run.remote(snapshot, share))

    def collect(self) -> list[tuple[Episode, bool]]:
        """Wait for the submitted jobs (at most ``loop.worker_timeout`` seconds)."""
        pending, self._pending = self._pending, []
        try:
            shares = self._ray.get(pending, timeout=self.timeout)
        except self._ray.exceptions.GetTimeoutError:
            raise RuntimeError(f"rollout workers timed out after {self.timeout:.0f} s") from None
        return [episode for share in shares for episode in share]

    def close(self) -> None:
        for actor in self.actors:
            self._ray.kill(actor)
        self.actors, self._pending = [], []
        if self._owns_ray:
            self._ray.shutdown()
            self._owns_ray = False
