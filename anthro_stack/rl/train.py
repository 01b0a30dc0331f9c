"""The training loop: collect with exploration, relabel with HER, update DDPG, evaluate.

Per epoch (paper 5.2): set the clip limit from the schedule; ``episodes_per_epoch`` episodes,
an update (``gradient_steps`` gradient steps, then a target-network step) after every
``episodes_per_update`` of them; then ``eval_episodes`` deterministic episodes with fixed seeds.
Every epoch commits its state in one atomic step (:meth:`Trainer.save`): the replay buffer is
written to ``buffer-<episodes>.npz``, then the checkpoint (networks, optimizers, normalizers, RNG
states, the episode counter, the epoch, the progress rows so far and the name of that buffer
file) is renamed into place as ``checkpoint.pt`` - that rename is the commit. ``progress.csv``
is derived from the committed checkpoint, and older buffer files are removed after it. A kill
at any point leaves either the old or the new epoch, never a mixture: no duplicated row, no
buffer of another epoch. ``resume`` continues exactly: episode seeds derive from the run seed
and the episode counter, and all random state is restored.
"""

from __future__ import annotations

import csv
import json
import pickle
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from tqdm import tqdm

from anthro_stack.config import MAX_EPISODE_STEPS, from_dict
from anthro_stack.fileio import atomic_path, write_bytes_atomic
from anthro_stack.rl.collector import EpisodeJob, ProcessCollector, RayCollector, run_episode
from anthro_stack.rl.config import TrainConfig, discount, migrate_config
from anthro_stack.rl.ddpg import DDPG, cpu_bf16_flags
from anthro_stack.rl.finetune import FinetuneAgent
from anthro_stack.rl.her import Batch, EpisodeBuffer

CHECKPOINT = "checkpoint.pt"
PROGRESS = "progress.csv"
#: the loop settings a resumed run may change (:meth:`Trainer.load`)
RESUMABLE = ("epochs", "collector", "worker_timeout", "workers", "ray_address")
CSV_FIELDS = (
    "epoch",
    "success_rate",
    "critic_loss",
    "actor_loss",
    "bc_loss",
    "q_mean",
    "q_bias",
    "clip_limit",
    "env_steps",
    "gradient_steps",
    "steps_per_s",
    "wall_s",
)


class CheckpointError(ValueError):
    """A checkpoint that is corrupt, foreign or of another run shape."""


@dataclass(frozen=True)
class Demonstrations:
    """Expert episodes as arrays: o (E, T+1, n), ag (E, T+1, 3), g (E, T, 3), a (E, T, 4)."""

    o: np.ndarray
    ag: np.ndarray
    g: np.ndarray
    a: np.ndarray


def make_agent(cfg: TrainConfig, n_obs: int, n_goal: int, n_action: int, gamma: float) -> DDPG:
    """The run's learner: plain DDPG, or the fine-tuning agent when ``finetune.method`` says so
    (``gamma``: the discount, :func:`anthro_stack.rl.config.discount`)."""
    if cfg.finetune.method == "none":
        return DDPG(n_obs, n_goal, n_action, cfg.ddpg, cfg.demo, gamma, cfg.finetune.tau)
    return FinetuneAgent(n_obs, n_goal, n_action, cfg.ddpg, cfg.demo, gamma, cfg.finetune)


class Trainer:
    """Holds one run's agent, buffers, RNG and logs."""

    def __init__(
        self,
        cfg: TrainConfig,
        make_env: Callable[[], gym.Env],
        out: Path,
        seed: int,
        demos: Demonstrations | None = None,
    ) -> None:
        self.cfg, self.out, self.seed = cfg, Path(out), seed
        torch.set_num_threads(cfg.loop.threads)
        torch.manual_seed(seed)
        self.rng = np.random.default_rng(seed)
        self.env = make_env()
        self.eval_env = self.env
        self.collector: ProcessCollector | RayCollector | None = None
        if cfg.loop.collector == "process":
            self.collector = ProcessCollector(
                make_env, cfg, seed, timeout=cfg.loop.worker_timeout, workers=cfg.loop.workers
            )
        elif cfg.loop.collector == "ray":
            self.collector = RayCollector(make_env, cfg, seed)
        self.compute_reward = self.env.unwrapped.compute_reward  # type: ignore[attr-defined]
        spec = self.env.spec
        self.T = (
            int(spec.max_episode_steps) if spec and spec.max_episode_steps else MAX_EPISODE_STEPS
        )
        space = self.env.observation_space
        n = int(space["observation"].shape[0])  # type: ignore[index]
        self.goal_size = int(space["desired_goal"].shape[0])  # type: ignore[index]
        self.action_size = int(self.env.action_space.shape[0])  # type: ignore[index]
        gamma = discount(cfg.ddpg, self.T)
        self.agent = make_agent(cfg, n, self.goal_size, self.action_size, gamma)
        self._bound_actor(cfg.schedule.limit(0))  # (pre-training acts and learns bounded too)
        self.buffer = EpisodeBuffer(
            cfg.her.buffer_episodes, self.T, n, self.goal_size, self.action_size
        )
        self.demo_buffer: EpisodeBuffer | None = None
        self.epoch = 0
        self.episodes = 0
        self.env_steps = 0
        self.gradient_steps = 0  # optimizer steps of the updates, pre-training included
        #: the progress rows of the epochs run so far (committed with each checkpoint)
        self.rows: list[dict[str, float]] = []
        self.q_bias = float("nan")  # set by evaluate()
        #: called with the name of each step of :meth:`save` (tests kill the commit there)
        self.commit_hook: Callable[[str], None] | None = None
        if demos is not None and cfg.demo.mode != "none":
            d = demos
            if cfg.demo.episodes:
                d = Demonstrations(*(x[: cfg.demo.episodes] for x in (d.o, d.ag, d.g, d.a)))
            if cfg.schedule.mode == "clip":
                # recorded in scale mode at the recorded limit: the motion in metres, inside
                # the limit the first epochs execute
                metres = d.a * cfg.demo.recorded_clip_limit
                lim = cfg.schedule.limit(0)
                d = Demonstrations(d.o, d.ag, d.g, np.clip(metres, -lim, lim))
            else:
                scale = cfg.demo.recorded_clip_limit / cfg.schedule.limit(0)
                if scale != 1.0:
                    d = Demonstrations(d.o, d.ag, d.g, np.clip(d.a * scale, -1.0, 1.0))
            if d.a.shape[1] != self.T or d.o.shape[2] != n:
                raise ValueError(
                    f"demonstrations have shape {d.o.shape}, expected (E, {self.T + 1}, {n})"
                )
            target = self.buffer
            if cfg.demo.mode == "bc":
                self.demo_buffer = EpisodeBuffer(
                    len(d.a), self.T, n, self.goal_size, self.action_size
                )
                target = self.demo_buffer
            target.add(d.o, d.ag, d.g, d.a)
            self._update_normalizers(d.o, d.ag, d.g)
        self.out.mkdir(parents=True, exist_ok=True)

    def _update_normalizers(self, o: np.ndarray, ag: np.ndarray, g: np.ndarray) -> None:
        self.agent.o_norm.update(o.reshape(-1, o.shape[-1]))
        k = self.goal_size
        self.agent.g_norm.update(np.concatenate([g.reshape(-1, k), ag.reshape(-1, k)]))

    def pretrain(self, progress: bool = True) -> dict[str, float]:
        """Pre-training on the demonstrations (before epoch 0, mode "bc"): behaviour cloning of
        the actor on the expert's own goals, then critic-only steps on relabelled batches.
        Returns the last losses and the evaluation success of the pre-trained actor (NaN
        where a phase did not run)."""
        demo, buf = self.cfg.demo, self.demo_buffer
        nan = float("nan")
        out = {"bc_loss": nan, "critic_loss": nan, "q_mean": nan, "success_rate": nan}
        if buf is None or not (demo.bc.pretrain_bc_steps or demo.bc.pretrain_critic_steps):
            return out
        n, p = self.cfg.ddpg.batch_size, self.cfg.her.relabel_probability
        smooth = self.cfg.ddpg.action_rate > 0
        for _ in tqdm(
            range(demo.bc.pretrain_bc_steps), "pretrain actor (BC)", disable=not progress
        ):
            out["bc_loss"] = self.agent.behaviour_cloning_step(
                buf.sample(n, self.rng, self.compute_reward, 0.0, next_obs=smooth)
            )
            self.gradient_steps += 1
        self.agent.sync_targets()
        steps = demo.bc.pretrain_critic_steps
        for i in tqdm(range(steps), "pretrain critic", disable=not progress):
            out.update(self.agent.update_critic(self._sample(buf, n, p)))
            self.gradient_steps += 1
            if (i + 1) % self.cfg.loop.gradient_steps == 0:
                self.agent.update_targets()
        limit = self.cfg.schedule.limit(0)
        out["success_rate"] = self.evaluate(limit)
        out["q_bias"] = self.q_bias
        return out

    def evaluate(self, limit: float) -> float:
        """Deterministic success rate over the fixed evaluation seeds (with a worker, it runs
        the second half of them meanwhile). Also sets :attr:`q_bias`: the mean over those
        episodes of Q(o_0, g, a_0) - G_0, the critic's value of the first step minus the
        discounted return the episode really got (0: calibrated; > 0: optimistic)."""
        cfg = self.cfg
        self._bound_actor(limit)
        jobs = [
            EpisodeJob(cfg.loop.eval_seed + i, limit, False, cfg.schedule.mode)
            for i in range(cfg.loop.eval_episodes)
        ]
        if not jobs:
            self.q_bias = float("nan")
            return float("nan")
        mine, theirs = jobs, []
        if self.collector is not None:
            mine, theirs = jobs[: len(jobs) // 2], jobs[len(jobs) // 2 :]
            self.collector.submit(self.agent.acting_policy(), theirs)
        done = [
            run_episode(self.eval_env, self.agent.acting_policy(), j, cfg, self.seed) for j in mine
        ]
        if theirs:
            done += self.collector.collect()  # type: ignore[union-attr]
        gamma = self.agent.gamma
        bias = []
        for ep, _ in done:
            r = np.asarray(self.compute_reward(ep["ag"][1:], ep["g"], None), dtype=float)
            g0 = float(np.sum(r * gamma ** np.arange(len(r))))
            q0 = float(self.agent.q_values(ep["o"][:1], ep["g"][:1], ep["a"][:1])[0])
            bias.append(q0 - g0)
        self.q_bias = float(np.mean(bias))
        return float(np.mean([ok for _, ok in done]))

    def _bound_actor(self, limit: float) -> None:
        """In clip mode the actor's output is bounded by the limit in force (:class:`~anthro_
        stack.rl.networks.Actor`), so acting, the actor loss and the TD target all evaluate the
        critic at executable actions only."""
        if self.cfg.schedule.mode == "clip":
            self.agent.set_action_limit(limit)

    def episode_seed(self) -> int:
        return self.seed * 10_000_000 + self.episodes

    def close(self) -> None:
        """Stop the episode worker (if any) and close the env."""
        if self.collector is not None:
            self.collector.close()
            self.collector = None
        self.env.close()

    def _jobs(self, limit: float) -> list[EpisodeJob]:
        """The next update's exploration episodes (seeds from the run seed and a counter)."""
        n = self.cfg.loop.episodes_per_update * self.cfg.loop.rollout_workers
        mode = self.cfg.schedule.mode
        jobs = [EpisodeJob(self.episode_seed() + i, limit, True, mode) for i in range(n)]
        self.episodes += n
        return jobs

    def _store(self, episodes: list[tuple[dict[str, np.ndarray], bool]]) -> None:
        for ep, _ in episodes:
            self.env_steps += len(ep["a"])
            self.buffer.add(ep["o"], ep["ag"], ep["g"], ep["a"])
            if not self.agent.normalizers_frozen:
                self._update_normalizers(ep["o"], ep["ag"], ep["g"])

    def _sample(self, buffer: EpisodeBuffer, n: int, relabel: float) -> Batch:
        """A batch with the run's TD horizon (``finetune.n_step``) and, with
        ``finetune.mc_lower_bound``, the stored returns that bound the target from below."""
        ft = self.cfg.finetune
        return buffer.sample(
            n, self.rng, self.compute_reward, relabel, ft.n_step, self.agent.gamma,
            mc_return=ft.mc_lower_bound,
            next_obs=self.cfg.ddpg.action_rate > 0,
        )  # fmt: skip

    def _update(self, losses: list[dict[str, float]]) -> None:
        cfg = self.cfg
        p = cfg.her.relabel_probability
        # each step averages one mini-batch per rollout worker: one batch of them all
        batch_size = cfg.ddpg.batch_size * cfg.loop.rollout_workers
        for _ in range(cfg.loop.gradient_steps):
            batch = self._sample(self.buffer, batch_size, p)
            demo = None
            if self.demo_buffer is not None:
                demo = self._sample(
                    self.demo_buffer, cfg.demo.bc.demo_batch_size, p if cfg.demo.bc.relabel else 0.0
                )
            losses.append(
                self.agent.update(batch, demo, rl=self.epoch >= cfg.demo.bc.rl_start_epoch)
            )
            self.gradient_steps += 1
        self.agent.update_targets()

    def run_epoch(self) -> dict[str, float]:
        """One epoch (module docstring). With ``loop.collector = "process"`` the worker runs
        the next update's episodes while this process does the current update, so those
        episodes act with the actor from before that update (one update of lag); the first
        episodes of every epoch are collected with the current actor."""
        cfg = self.cfg
        limit = cfg.schedule.limit(self.epoch)
        self._bound_actor(limit)
        if isinstance(self.agent, FinetuneAgent) and self.epoch >= cfg.demo.bc.rl_start_epoch:
            self.agent.start_finetuning()  # before this epoch's first episode is stored
        if cfg.demo.bc.rl_lr_actor and self.epoch >= cfg.demo.bc.rl_start_epoch:
            for group in self.agent.actor_opt.param_groups:
                group["lr"] = cfg.demo.bc.rl_lr_actor
        t0 = time.perf_counter()
        losses: list[dict[str, float]] = []
        steps0 = self.env_steps
        cycles = cfg.loop.episodes_per_epoch // cfg.loop.episodes_per_update
        if not isinstance(self.collector, ProcessCollector):
            # each cycle's episodes with the current actor, here or on the rollout workers
            for _ in range(cycles):
                jobs = self._jobs(limit)
                if self.collector is None:
                    episodes = [
                        run_episode(self.env, self.agent.acting_policy(), j, cfg, self.seed)
                        for j in jobs
                    ]
                else:
                    self.collector.submit(self.agent.acting_policy(), jobs)
                    episodes = self.collector.collect()
                self._store(episodes)
                self._update(losses)
        else:
            self.collector.submit(self.agent.acting_policy(), self._jobs(limit))
            episodes = self.collector.collect()
            for c in range(cycles):
                self._store(episodes)
                more = c + 1 < cycles
                if more:
                    self.collector.submit(self.agent.acting_policy(), self._jobs(limit))
                self._update(losses)
                if more:
                    episodes = self.collector.collect()
        train_s = time.perf_counter() - t0
        success_rate = self.evaluate(limit)
        mean = {
            k: float(np.mean([x[k] for x in losses])) if losses else float("nan")
            for k in ("critic_loss", "actor_loss", "bc_loss", "q_mean")
        }
        row = {
            "epoch": self.epoch,
            "success_rate": success_rate,
            **mean,
            "q_bias": self.q_bias,
            "clip_limit": limit,
            "env_steps": self.env_steps,
            "gradient_steps": self.gradient_steps,
            "steps_per_s": (self.env_steps - steps0) / train_s,
            "wall_s": time.perf_counter() - t0,
        }
        self.epoch += 1
        return row

    # --- persistence ----------------------------------------------------------------------
    def _step(self, name: str) -> None:
        if self.commit_hook is not None:
            self.commit_hook(name)

    def save(self) -> None:
        """Commit this epoch's state atomically (module docstring)."""
        buffer_name = f"buffer-{self.episodes:09d}.npz"
        state = {
            "format": "anthro_stack.rl.checkpoint/1",
            "agent": self.agent.state_dict(),
            "epoch": self.epoch,
            "episodes": self.episodes,
            "env_steps": self.env_steps,
            "gradient_steps": self.gradient_steps,
            "seed": self.seed,
            "rng": json.dumps(self.rng.bit_generator.state),
            "torch_rng": torch.get_rng_state(),
            "config": json.dumps(self.cfg.to_dict()),
            "rows": json.dumps(self.rows),
            "buffer_file": buffer_name,
            "buffer_shape": [self.buffer.size, self.buffer.next],
        }
        self._step("buffer")
        with atomic_path(self.out / buffer_name) as tmp, open(tmp, "wb") as f:
            np.savez(f, **self.buffer.state_dict())  # type: ignore[arg-type]
        self._step("checkpoint")
        with atomic_path(self.out / CHECKPOINT) as tmp:
            torch.save(state, tmp)
            self._step("commit")
        # committed; what follows is derived from the checkpoint and redone on resume
        self._step("progress")
        self._write_progress()
        self._step("cleanup")
        for old in self.out.glob("buffer-*.npz"):
            if old.name != buffer_name:
                old.unlink()

    def _write_progress(self) -> None:
        with atomic_path(self.out / PROGRESS) as tmp, open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, CSV_FIELDS)
            writer.writeheader()
            writer.writerows(self.rows)

    def load(self) -> None:
        path = self.out / CHECKPOINT
        state = load_checkpoint(path)
        # A resumed run may change only RESUMABLE: the epoch budget (to train longer) and
        # where its episodes run (the collector, at one update of policy lag for "process").
        # (a stored config in today's layout, fields added since at their defaults)
        stored = from_dict(TrainConfig, migrate_config(json.loads(state["config"])))
        saved = json.loads(json.dumps(stored.to_dict()))
        wanted = json.loads(json.dumps(self.cfg.to_dict()))
        for key in RESUMABLE:
            saved["loop"].pop(key, None)
            wanted["loop"].pop(key, None)
        if saved != wanted:
            may = ", ".join(f"loop.{k}" for k in RESUMABLE)
            raise CheckpointError(
                f"{path} was written with another config (only {may} may differ on "
                "resume); refusing to resume"
            )
        self.agent.load_state_dict(state["agent"])
        self.epoch, self.episodes = int(state["epoch"]), int(state["episodes"])
        self.env_steps = int(state["env_steps"])
        self.gradient_steps = int(state.get("gradient_steps", 0))
        self.rng.bit_generator.state = json.loads(state["rng"])
        torch.set_rng_state(state["torch_rng"])
        self.rows = json.loads(state["rows"])
        buffer_path = self.out / str(state["buffer_file"])
        try:
            with np.load(buffer_path) as data:
                arrays = {k: data[k] for k in data.files}
        except (OSError, ValueError) as exc:  # missing, truncated, or pickled object arrays
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            msg = f"{buffer_path}: not a readable replay buffer ({reason})"
            raise CheckpointError(msg) from exc
        got = [int(arrays.get(k, np.array(-1))) for k in ("size", "next")]
        if got != list(state["buffer_shape"]):
            raise CheckpointError(
                f"{buffer_path} holds a ring buffer at (size, next) = {got}, {path} expects "
                f"{list(state['buffer_shape'])}; refusing to resume"
            )
        self.buffer.load_state_dict(arrays)
        self._write_progress()  # derived from the committed checkpoint (no duplicate rows)


def load_checkpoint(path: Path) -> dict[str, Any]:
    """Load a checkpoint with ``weights_only=True``; refuse corrupt or foreign files."""
    if not Path(path).is_file():
        raise CheckpointError(f"no checkpoint at {path}")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        # torch's message spans several lines and suggests weights_only=False: never that.
        raise CheckpointError(
            f"{path} is not a readable checkpoint: refused by the safe loader (it holds "
            "objects other than tensors and plain containers, which this project never writes)"
        ) from exc
    except Exception as exc:  # torch raises several types for corrupt or truncated files
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CheckpointError(f"{path} is not a readable checkpoint: {reason}") from exc
    if not isinstance(state, dict) or state.get("format") != "anthro_stack.rl.checkpoint/1":
        raise CheckpointError(f"{path} is not an anthro_stack training checkpoint")
    return state


def train(
    cfg: TrainConfig,
    make_env: Callable[[], gym.Env],
    out: Path,
    seed: int,
    demos: Demonstrations | None = None,
    resume: bool = False,
    progress: bool = True,
) -> list[dict[str, float]]:
    """Run (or resume) a training run into ``out``; returns the CSV rows written this call."""
    out = Path(out)
    trainer = Trainer(cfg, make_env, out, seed, demos)
    try:
        if resume:
            trainer.load()
        else:
            config = {
                "seed": seed,
                **cfg.to_dict(),
                "precision_resolved": trainer.agent.precision,
                "cpu_bf16_flags": cpu_bf16_flags(),
            }
            write_bytes_atomic(out / "config.json", json.dumps(config, indent=2).encode())
            t0 = time.perf_counter()
            pre = trainer.pretrain(progress)
            if cfg.demo.bc.pretrain_bc_steps or cfg.demo.bc.pretrain_critic_steps:
                pre = {**pre, "wall_s": time.perf_counter() - t0}
                write_bytes_atomic(out / "pretrain.json", json.dumps(pre, indent=2).encode())
            # A checkpoint before epoch 0: a resume continues from here without pre-training
            # again, and ``loop.epochs = 0`` packages the pre-trained actor alone.
            trainer.save()
        from torch.utils.tensorboard import SummaryWriter

        writer = SummaryWriter(str(out / "tb"))
        rows = []
        bar = tqdm(
            range(trainer.epoch, cfg.loop.epochs),
            desc=f"train {cfg.task} s{seed}",
            unit="epoch",
            disable=not progress,
            initial=trainer.epoch,
            total=cfg.loop.epochs,
        )
        for _ in bar:
            row = trainer.run_epoch()
            rows.append(row)
            trainer.rows.append(row)
            trainer.save()  # the epoch's commit: checkpoint, buffer and row together
            for k, v in row.items():
                if k != "epoch":
                    writer.add_scalar(k, v, int(row["epoch"]))
            writer.flush()
            bar.set_postfix(
                success=f"{row['success_rate']:.2f}",
                critic=f"{row['critic_loss']:.3f}",
                q=f"{row['q_mean']:.2f}",
                sps=f"{row['steps_per_s']:.0f}",
                clip=row["clip_limit"],
            )
        writer.close()
    finally:
        trainer.close()
    return rows
