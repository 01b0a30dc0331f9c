"""DDPG + HER learns a small sparse-reward goal task; train/resume round trip (slow)."""

from __future__ import annotations

import contextlib
import dataclasses
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from anthro_stack.config import ConfigError
from anthro_stack.rl.config import (
    BCConfig,
    DDPGConfig,
    DemoConfig,
    HERConfig,
    LoopConfig,
    TrainConfig,
)
from anthro_stack.rl.train import CheckpointError, Demonstrations, Trainer, load_checkpoint, train


class PointReach(gym.Env):
    """A 2-D point moved by its action (0.1 per step) to a goal; sparse reward, 20 steps."""

    def __init__(self) -> None:
        box = gym.spaces.Box
        self.observation_space = gym.spaces.Dict(
            {
                "observation": box(-2, 2, (2,), np.float64),
                "achieved_goal": box(-2, 2, (2,), np.float64),
                "desired_goal": box(-2, 2, (2,), np.float64),
            }
        )
        self.action_space = box(-1, 1, (2,), np.float32)
        self.p = np.zeros(2)
        self.g = np.zeros(2)

    def compute_reward(self, ag, g, info):  # type: ignore[no-untyped-def]
        return -(np.linalg.norm(ag - g, axis=-1) > 0.1).astype(np.float32)

    def _obs(self):  # type: ignore[no-untyped-def]
        return {
            "observation": self.p.copy(),
            "achieved_goal": self.p.copy(),
            "desired_goal": self.g.copy(),
        }

    def reset(self, *, seed=None, options=None):  # type: ignore[no-untyped-def]
        super().reset(seed=seed)
        self.p = self.np_random.uniform(-1, 1, 2)
        self.g = np.clip(self.p + self.np_random.uniform(-0.8, 0.8, 2), -1, 1)
        return self._obs(), {}

    def step(self, a):  # type: ignore[no-untyped-def]
        self.p = np.clip(self.p + 0.1 * np.clip(a, -1, 1), -2, 2)
        ok = bool(np.linalg.norm(self.p - self.g) <= 0.1)
        return self._obs(), float(ok) - 1.0, False, False, {"is_success": ok}


gym.register("TestPointReach-v0", entry_point=PointReach, max_episode_steps=20)


def make_point_reach() -> gym.Env:
    """Module-level factory: picklable, so the episode worker process can build it."""
    return gym.make("TestPointReach-v0")


TINY = TrainConfig(
    ddpg=DDPGConfig(hidden=64, layers=2, batch_size=128),
    her=HERConfig(k=4, buffer_episodes=2000),
    loop=LoopConfig(
        epochs=12, episodes_per_epoch=20, episodes_per_update=2, gradient_steps=20, eval_episodes=20
    ),
)


@pytest.mark.slow
def test_ddpg_her_solves_point_reach(tmp_path: Path):
    rows = train(
        TINY, lambda: gym.make("TestPointReach-v0"), tmp_path / "run", seed=0, progress=False
    )
    assert max(r["success_rate"] for r in rows) >= 0.8, [r["success_rate"] for r in rows]


@pytest.mark.slow
def test_resume_continues_exactly(tmp_path: Path):
    cfg = dataclasses.replace(TINY, loop=dataclasses.replace(TINY.loop, epochs=2))
    make = lambda: gym.make("TestPointReach-v0")  # noqa: E731
    full = train(cfg, make, tmp_path / "full", seed=3, progress=False)
    one = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, epochs=1))
    train(one, make, tmp_path / "part", seed=3, progress=False)
    # resume the 1-epoch run to 2 epochs: same config as `full` from here on
    resumed = train_resume(cfg, make, tmp_path / "part")
    for k in ("success_rate", "critic_loss", "q_mean", "env_steps"):
        assert resumed[0][k] == full[1][k], k


def train_resume(cfg, make, out):  # type: ignore[no-untyped-def]
    """Resume with a larger epoch budget (the one setting a resume may change)."""
    return train(cfg, make, out, seed=3, resume=True, progress=False)


def test_resume_refuses_another_config(tmp_path: Path):
    cfg = dataclasses.replace(
        TINY, loop=dataclasses.replace(TINY.loop, epochs=1, episodes_per_epoch=2, eval_episodes=1)
    )
    make = lambda: gym.make("TestPointReach-v0")  # noqa: E731
    train(cfg, make, tmp_path / "run", seed=0, progress=False)
    other = dataclasses.replace(cfg, ddpg=dataclasses.replace(cfg.ddpg, lr_actor=5e-4))
    with pytest.raises(CheckpointError, match="another config"):
        train(other, make, tmp_path / "run", seed=0, resume=True, progress=False)


def test_resume_may_move_the_episodes_to_the_process_collector(tmp_path: Path):
    """Where episodes run may change on resume (to give a long run both cores); the run goes on
    from its checkpoint with the next epoch."""
    loop = dataclasses.replace(TINY.loop, epochs=1, episodes_per_epoch=2, eval_episodes=1)
    cfg = dataclasses.replace(TINY, loop=loop)
    train(cfg, make_point_reach, tmp_path / "run", seed=0, progress=False)
    more = dataclasses.replace(cfg, loop=dataclasses.replace(loop, epochs=2, collector="process"))
    rows = train(more, make_point_reach, tmp_path / "run", seed=0, resume=True, progress=False)
    assert [r["epoch"] for r in rows] == [1]


def point_reach_demos(episodes: int) -> Demonstrations:
    """A straight-to-the-goal expert on PointReach, recorded as demonstrations."""
    env = gym.make("TestPointReach-v0")
    o, ag, g, a = [], [], [], []
    for i in range(episodes):
        obs, _ = env.reset(seed=10_000 + i)
        eo, eag, eg, ea = [obs["observation"]], [obs["achieved_goal"]], [], []
        for _ in range(20):
            act = np.clip((obs["desired_goal"] - obs["observation"]) / 0.1, -1, 1)
            eg.append(obs["desired_goal"])
            ea.append(act)
            obs, *_ = env.step(act)
            eo.append(obs["observation"])
            eag.append(obs["achieved_goal"])
        o.append(eo), ag.append(eag), g.append(eg), a.append(ea)
    return Demonstrations(*(np.array(x) for x in (o, ag, g, a)))


def test_behaviour_cloning_pretraining_imitates_the_expert(tmp_path: Path):
    cfg = dataclasses.replace(
        TINY,
        demo=DemoConfig(
            mode="bc",
            recorded_clip_limit=0.5,
            bc=BCConfig(pretrain_bc_steps=400, pretrain_critic_steps=40),
        ),
    )
    trainer = Trainer(
        cfg, lambda: gym.make("TestPointReach-v0"), tmp_path, 0, point_reach_demos(40)
    )
    before = trainer.evaluate(0.5)
    out = trainer.pretrain(progress=False)
    assert out["success_rate"] >= 0.8 > before, (before, out)
    assert np.isfinite(out["critic_loss"]) and out["bc_loss"] < 0.1
    # the targets start from the pre-trained actor (up to the round-off of averaging)
    for w, wt in zip(
        trainer.agent.actor.parameters(), trainer.agent.actor_target.parameters(), strict=True
    ):
        assert torch.allclose(w, wt, atol=1e-6)


def test_pretraining_needs_the_bc_mode():
    with pytest.raises(ConfigError, match=r'demo\.bc\] settings need demo.mode = "bc"'):
        DemoConfig(mode="init", bc=BCConfig(pretrain_bc_steps=10))


def test_rl_phase_actor_learning_rate(tmp_path: Path):
    """demo.bc.rl_lr_actor takes over from demo.bc.rl_start_epoch on; before, ddpg.lr_actor."""
    with pytest.raises(ConfigError, match=r"demo\.bc"):
        DemoConfig(mode="init", bc=BCConfig(rl_lr_actor=1e-4))
    cfg = dataclasses.replace(
        TINY,
        ddpg=dataclasses.replace(TINY.ddpg, lr_actor=1e-3),
        demo=DemoConfig(mode="bc", bc=BCConfig(rl_start_epoch=1, rl_lr_actor=1e-4)),
        loop=dataclasses.replace(TINY.loop, episodes_per_epoch=2, eval_episodes=1),
    )
    trainer = Trainer(cfg, make_point_reach, tmp_path, 0, point_reach_demos(4))
    lrs = []
    for _ in range(2):
        trainer.run_epoch()
        lrs.append([g["lr"] for g in trainer.agent.actor_opt.param_groups])
    trainer.close()
    assert lrs == [[1e-3], [1e-4]]


def test_corrupt_or_foreign_checkpoint_is_refused(tmp_path: Path):
    bad = tmp_path / "checkpoint.pt"
    bad.write_bytes(b"garbage")
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_checkpoint(bad)
    import torch

    torch.save({"hello": 1}, bad)
    with pytest.raises(CheckpointError, match="not an anthro_stack"):
        load_checkpoint(bad)
    with pytest.raises(CheckpointError, match="no checkpoint"):
        load_checkpoint(tmp_path / "missing.pt")


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_process_collector_matches_serial_collection(tmp_path: Path, workers: int):
    """An episode is a function of its job and the actor: the workers record the same data,
    handed back in job order whatever their count."""
    from anthro_stack.rl.collector import EpisodeJob, run_episode

    loop = dataclasses.replace(TINY.loop, collector="process", workers=workers)
    cfg = dataclasses.replace(TINY, loop=loop)
    trainer = Trainer(cfg, make_point_reach, tmp_path, 0)
    try:
        assert trainer.collector is not None
        assert len(trainer.collector.processes) == workers
        jobs = [EpisodeJob(5 + k, 0.5, k % 2 == 0) for k in range(5)]
        trainer.collector.submit(trainer.agent.acting_policy(), jobs)
        remote = trainer.collector.collect()
        local = [run_episode(trainer.env, trainer.agent.acting_policy(), j, cfg, 0) for j in jobs]
        for (ep_r, ok_r), (ep_l, ok_l) in zip(remote, local, strict=True):
            assert ok_r == ok_l
            for k in ("o", "ag", "g", "a"):
                np.testing.assert_array_equal(ep_r[k], ep_l[k])
        with pytest.raises(RuntimeError, match="without a submitted batch"):
            trainer.collector.collect()
    finally:
        trainer.close()


@pytest.mark.slow
def test_process_collector_run_learns_and_resumes(tmp_path: Path):
    cfg = dataclasses.replace(TINY, loop=dataclasses.replace(TINY.loop, collector="process"))
    rows = train(cfg, make_point_reach, tmp_path / "run", seed=0, progress=False)
    assert max(r["success_rate"] for r in rows) >= 0.8, [r["success_rate"] for r in rows]


def test_pretraining_alone_writes_a_checkpoint_that_resumes(tmp_path: Path):
    demo = DemoConfig(mode="bc", recorded_clip_limit=0.5, bc=BCConfig(pretrain_bc_steps=50))
    loop = dataclasses.replace(TINY.loop, epochs=0, episodes_per_epoch=2, eval_episodes=2)
    cfg = dataclasses.replace(TINY, demo=demo, loop=loop)
    demos = point_reach_demos(5)
    assert train(cfg, make_point_reach, tmp_path / "run", 0, demos, progress=False) == []
    state = load_checkpoint(tmp_path / "run" / "checkpoint.pt")
    assert state["epoch"] == 0 and (tmp_path / "run" / "pretrain.json").is_file()
    more = dataclasses.replace(cfg, loop=dataclasses.replace(loop, epochs=1))
    rows = train(more, make_point_reach, tmp_path / "run", 0, demos, resume=True, progress=False)
    assert [r["epoch"] for r in rows] == [0]


class Killed(Exception):
    """Stands for the process dying at one step of the epoch commit."""


@pytest.mark.parametrize("step", ["buffer", "checkpoint", "commit", "progress", "cleanup"])
def test_kill_at_each_step_of_the_commit_resumes_without_duplicates(tmp_path: Path, step: str):
    """Kill the run inside the commit of epoch 1; the resumed run writes exactly the rows of an
    uninterrupted one (no duplicate, none missing) with the same numbers, and a buffer from the
    same epoch as its checkpoint."""
    import csv

    cfg = dataclasses.replace(
        TINY, loop=dataclasses.replace(TINY.loop, epochs=3, episodes_per_epoch=4, eval_episodes=2)
    )
    full = train(cfg, make_point_reach, tmp_path / "full", seed=1, progress=False)

    out = tmp_path / "killed"
    trainer = Trainer(cfg, make_point_reach, out, 1)
    trainer.save()
    try:
        for epoch in range(2):
            trainer.rows.append(trainer.run_epoch())
            if epoch == 1:

                def hook(name: str) -> None:
                    if name == step:
                        raise Killed(name)

                trainer.commit_hook = hook
            with pytest.raises(Killed) if epoch == 1 else contextlib.nullcontext():
                trainer.save()
    finally:
        trainer.close()
    resumed = train(cfg, make_point_reach, out, seed=1, resume=True, progress=False)
    with open(out / "progress.csv") as f:
        epochs = [int(r["epoch"]) for r in csv.DictReader(f)]
    assert epochs == [0, 1, 2]
    with open(tmp_path / "full" / "progress.csv") as f:
        ref = list(csv.DictReader(f))
    with open(out / "progress.csv") as f:
        got = list(csv.DictReader(f))
    for a, b in zip(ref, got, strict=True):
        for k in ("success_rate", "critic_loss", "q_mean", "env_steps"):
            assert a[k] == b[k], (step, k)
    assert resumed[-1]["env_steps"] == full[-1]["env_steps"]
    assert len(list(out.glob("buffer-*.npz"))) == 1  # older buffers removed after a commit


def test_refused_checkpoint_and_buffer_errors_are_one_line_and_name_the_file(tmp_path: Path):
    import datetime

    bad = tmp_path / "checkpoint.pt"
    torch.save({"format": datetime.date(2026, 1, 1)}, bad)  # not on the safe loader's list
    with pytest.raises(CheckpointError) as info:
        load_checkpoint(bad)
    msg = str(info.value)
    assert str(bad) in msg and "\n" not in msg and "\x1b" not in msg
    assert "weights_only=False" not in msg

    cfg = dataclasses.replace(
        TINY, loop=dataclasses.replace(TINY.loop, epochs=1, episodes_per_epoch=2, eval_episodes=1)
    )
    train(cfg, make_point_reach, tmp_path / "run", seed=0, progress=False)
    (buffer,) = (tmp_path / "run").glob("buffer-*.npz")
    np.savez(
        buffer, o=np.array([datetime.date(2026, 1, 1)], dtype=object)
    )  # a pickled object array
    with pytest.raises(CheckpointError) as info:
        train(cfg, make_point_reach, tmp_path / "run", seed=0, resume=True, progress=False)
    msg = str(info.value)
    assert str(buffer) in msg and "\n" not in msg


def test_clip_mode_stores_the_executed_action(tmp_path: Path):
    """In "clip" mode the buffer holds the action as executed (metres, within the limit), so a
    later change of the limit does not change what a stored transition means."""
    from anthro_stack.config import ClipSchedule
    from anthro_stack.rl.collector import EpisodeJob, run_episode

    cfg = dataclasses.replace(TINY, schedule=ClipSchedule((0.5, 0.1), (0, 1), mode="clip"))
    trainer = Trainer(cfg, make_point_reach, tmp_path, 0)
    try:
        ep, _ = run_episode(
            trainer.env, trainer.agent.acting_policy(), EpisodeJob(5, 0.1, True, "clip"), cfg, 0
        )
        assert np.abs(ep["a"]).max() <= 0.1 + 1e-12
        assert [j.action_mode for j in trainer._jobs(0.1)] == ["clip", "clip"]
    finally:
        trainer.close()


def test_bf16_precision_trains_in_fp32_numbers_and_is_recorded(tmp_path: Path):
    """ddpg.precision = "bf16": the update runs under bf16 autocast, weights and losses stay
    fp32 and finite; the resolved choice and the CPU flags go into config.json."""
    import json

    from anthro_stack.rl.ddpg import resolve_precision

    assert resolve_precision("fp32") == "fp32" and resolve_precision("bf16") == "bf16"
    from anthro_stack.rl.ddpg import cpu_bf16_flags

    assert resolve_precision("auto") == ("bf16" if cpu_bf16_flags() else "fp32")
    with pytest.raises(ConfigError, match="precision"):
        DDPGConfig(precision="fp8")
    cfg = dataclasses.replace(
        TINY,
        ddpg=dataclasses.replace(TINY.ddpg, precision="bf16"),
        loop=dataclasses.replace(TINY.loop, epochs=1, episodes_per_epoch=4, eval_episodes=2),
    )
    rows = train(cfg, make_point_reach, tmp_path / "run", seed=0, progress=False)
    assert np.isfinite(rows[0]["critic_loss"]) and np.isfinite(rows[0]["actor_loss"])
    saved = json.loads((tmp_path / "run" / "config.json").read_text())
    assert saved["precision_resolved"] == "bf16" and isinstance(saved["cpu_bf16_flags"], list)
    state = load_checkpoint(tmp_path / "run" / "checkpoint.pt")
    assert all(v.dtype == torch.float32 for v in state["agent"]["actor"].values())


def test_a_stored_config_of_the_flat_demo_layout_migrates():
    from anthro_stack.config import from_dict
    from anthro_stack.rl.config import migrate_config

    old = {"task": "push", "demo": {"mode": "bc", "episodes": 10, "bc_weight": 2.0}}
    cfg = from_dict(TrainConfig, migrate_config(old))
    assert cfg.demo.bc.bc_weight == 2.0 and cfg.demo.episodes == 10
    assert old["demo"]["bc_weight"] == 2.0  # the stored table itself is left as it was


def test_bf16_without_bf16_units_warns_and_auto_picks_fp32(monkeypatch):
    """On a CPU without bf16 matrix units an explicit bf16 is kept with a warning naming the
    fix; "auto" resolves to fp32 there and to bf16 where the units are."""
    from anthro_stack.rl import ddpg

    monkeypatch.setattr(ddpg, "cpu_bf16_flags", lambda: [])
    with pytest.warns(RuntimeWarning, match="without bf16 matrix units.*'auto' picks fp32"):
        assert ddpg.resolve_precision("bf16") == "bf16"
    assert ddpg.resolve_precision("auto") == "fp32"
    monkeypatch.setattr(ddpg, "cpu_bf16_flags", lambda: ["amx_bf16"])
    assert ddpg.resolve_precision("auto") == "bf16"


def _record(nets, seen: list[float], actions_of) -> None:  # type: ignore[no-untyped-def]
    """Append max |a| of every evaluation of ``nets`` to ``seen`` (``actions_of(args, out)``
    picks the action)."""
    for net in nets:
        net.register_forward_hook(
            lambda _m, args, out: seen.append(float(actions_of(args, out).detach().abs().max()))
        )


def test_clip_mode_evaluates_the_critic_inside_the_executed_range_across_a_schedule_change(
    tmp_path: Path,
):
    """In clip mode the actor's output is the executed motion, bounded by the limit in force:
    neither acting, the actor loss, the TD target nor the evaluation's Q ever asks the critic
    about an action outside [-L, L], also with an actor saturated far beyond it; the new limit
    reaches the episodes, the evaluation and the progress row, and a resume across it."""
    from anthro_stack.config import ClipSchedule

    cfg = dataclasses.replace(
        TINY,
        schedule=ClipSchedule((0.5, 0.1), (0, 1), mode="clip"),
        loop=dataclasses.replace(
            TINY.loop, epochs=1, episodes_per_epoch=4, gradient_steps=4, eval_episodes=2
        ),
    )
    trainer = Trainer(cfg, make_point_reach, tmp_path / "run", 0)
    try:
        with torch.no_grad():  # saturate the tanh: the raw actor would say +-1 everywhere
            trainer.agent.actor.net[-1].weight.mul_(1e3)
            trainer.agent.actor_target.net[-1].weight.mul_(1e3)
        agent = trainer.agent
        critic: list[float] = []
        actor: list[float] = []
        _record((agent.critic, agent.critic_target), critic, lambda args, _out: args[1])
        _record((agent.actor, agent.actor_target), actor, lambda _args, out: out)
        rows = [trainer.run_epoch()]
        assert max(critic) <= 0.5 + 1e-6 and len(critic) > 8
        critic.clear()
        actor.clear()
        rows.append(trainer.run_epoch())
        assert [r["clip_limit"] for r in rows] == [0.5, 0.1]
        # the policy's actions (acting, actor loss, TD target) saturate at the new limit
        assert 0.09 < max(actor) <= 0.1 + 1e-6
        # the critic: at those, or at stored actions (executed under the old limit)
        stored = float(np.abs(trainer.buffer.a[: trainer.buffer.size]).max())
        assert stored <= 0.5 + 1e-6 and max(critic) <= stored + 1e-6
        last = np.abs(trainer.buffer.a[: trainer.buffer.size]).reshape(-1, 2)[-40:]
        assert last.max() <= 0.1 + 1e-6  # (float32 storage)
    finally:
        trainer.close()
    # resume across the change: the limit comes from the schedule at the resumed epoch
    cfg2 = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, epochs=3))
    train(cfg, make_point_reach, tmp_path / "r", seed=0, progress=False)
    rows = train(cfg2, make_point_reach, tmp_path / "r", seed=0, resume=True, progress=False)
    assert [r["clip_limit"] for r in rows] == [0.1, 0.1]


def test_scale_mode_actor_is_the_plain_tanh_actor():
    from anthro_stack.rl.networks import Actor

    torch.manual_seed(0)
    actor = Actor(4, 2, 16, 2)
    x = torch.randn(5, 4)
    assert torch.equal(actor(x), torch.tanh(actor.net(x)))
    actor.set_limit(0.1)
    with torch.no_grad():
        assert float(actor(x * 1e3).abs().max()) <= 0.1 + 1e-7
    with pytest.raises(ValueError, match="limit"):
        actor.set_limit(0.0)


@pytest.fixture(scope="module")
def local_ray():
    """A private Ray instance of 2 logical CPUs whose workers can import this test module."""
    ray = pytest.importorskip("ray")
    root = str(Path(__file__).resolve().parents[2])
    ray.init(
        num_cpus=2, include_dashboard=False, log_to_driver=False,
        runtime_env={"env_vars": {"PYTHONPATH": root}},
    )  # fmt: skip
    yield ray
    ray.shutdown()


@pytest.mark.slow  # (Ray's start: ~10 s)
def test_one_rollout_worker_on_ray_is_the_serial_run_and_more_scale_the_epoch(
    tmp_path: Path, local_ray
):
    """``loop.rollout_workers`` = 1 on the Ray collector: the serial run, bit for bit (the same
    episodes with the same actor, the same updates); 2 rollout workers: twice the episodes a
    cycle and twice the batch, on two actors."""
    loop = dataclasses.replace(
        TINY.loop, epochs=1, episodes_per_epoch=4, gradient_steps=3, eval_episodes=2
    )
    serial = dataclasses.replace(TINY, loop=loop)
    on_ray = dataclasses.replace(TINY, loop=dataclasses.replace(loop, collector="ray"))
    rows = [
        train(c, make_point_reach, tmp_path / name, seed=4, progress=False)
        for name, c in (("serial", serial), ("ray", on_ray))
    ]
    for a, b in zip(*rows, strict=True):
        for k in ("success_rate", "critic_loss", "actor_loss", "q_mean", "env_steps"):
            assert a[k] == b[k], k
    a, b = (load_checkpoint(tmp_path / name / "checkpoint.pt") for name in ("serial", "ray"))
    for name, w in a["agent"]["actor"].items():
        assert torch.equal(w, b["agent"]["actor"][name]), name
    two = dataclasses.replace(
        TINY, loop=dataclasses.replace(loop, collector="ray", rollout_workers=2)
    )
    rows2 = train(two, make_point_reach, tmp_path / "two", seed=4, progress=False)
    assert rows2[-1]["env_steps"] == 2 * rows[0][-1]["env_steps"]
    assert rows2[-1]["gradient_steps"] == rows[0][-1]["gradient_steps"]
