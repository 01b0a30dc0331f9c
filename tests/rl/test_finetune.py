"""Fine-tuning on a cloned actor: the residual starts at the clone and stays within its bound,
IBRL's acting rule picks by the critics, the ensemble is K critics, and runs resume exactly."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import torch

from anthro_stack.config import ConfigError
from anthro_stack.rl.config import BCConfig, DemoConfig, FinetuneConfig, TrainConfig
from anthro_stack.rl.finetune import FinetuneAgent
from anthro_stack.rl.her import Batch
from anthro_stack.rl.networks import CriticEnsemble
from anthro_stack.rl.train import Trainer, train
from tests.rl.test_learning import TINY, make_point_reach, point_reach_demos


def finetune_config(method: str, **loop: int) -> TrainConfig:
    return dataclasses.replace(
        TINY,
        demo=DemoConfig(
            mode="bc", recorded_clip_limit=0.5,
            bc=BCConfig(pretrain_bc_steps=300, rl_start_epoch=1, bc_weight=0.0),
        ),
        finetune=FinetuneConfig(method=method, residual_bound=0.2),
        loop=dataclasses.replace(
            TINY.loop, **{"epochs": 2, "episodes_per_epoch": 4, "eval_episodes": 4, **loop}
        ),
    )  # fmt: skip


def test_critic_ensemble_members_are_independent_linear_stacks():
    torch.manual_seed(0)
    ens = CriticEnsemble(3, 5, 2, 16, 2, layer_norm=False)
    x, a = torch.randn(7, 5), torch.randn(7, 2)
    q = ens(x, a)
    assert q.shape == (3, 7)
    for k in range(3):  # member k by hand: plain matmuls with its own weights
        h = torch.cat([x, a], -1)
        for layer in ens.layers:
            h = torch.relu(h @ layer.weight[k] + layer.bias[k])
        ref = (h @ ens.head.weight[k] + ens.head.bias[k]).squeeze(-1)
        torch.testing.assert_close(q[k], ref)


def test_finetune_needs_bc_demonstrations():
    with pytest.raises(ConfigError, match=r"finetune\.method"):
        FinetuneConfig(method="sac")
    with pytest.raises(ConfigError, match=r'demo\.mode = "bc"'):
        dataclasses.replace(TINY, finetune=FinetuneConfig(method="ibrl"))


@pytest.mark.parametrize("method", ["residual", "ibrl"])
def test_switch_starts_exactly_at_the_cloned_actor(tmp_path: Path, method: str):
    cfg = finetune_config(method)
    trainer = Trainer(cfg, make_point_reach, tmp_path, 0, point_reach_demos(20))
    try:
        trainer.pretrain(progress=False)
        agent = trainer.agent
        assert isinstance(agent, FinetuneAgent)
        rng = np.random.default_rng(0)
        o, g = rng.uniform(-1, 1, (64, 2)), rng.uniform(-1, 1, (64, 2))
        before = agent.act(o, g)
        agent.start_finetuning()
        np.testing.assert_allclose(agent.act(o, g), before, atol=1e-6)
        assert agent.bc_actor is not None
        assert not any(w.requires_grad for w in agent.bc_actor.parameters())
    finally:
        trainer.close()


def test_residual_never_leaves_its_bound(tmp_path: Path):
    cfg = finetune_config("residual", epochs=2)
    trainer = Trainer(cfg, make_point_reach, tmp_path, 0, point_reach_demos(20))
    try:
        trainer.pretrain(progress=False)
        for _ in range(2):
            trainer.run_epoch()
        agent = trainer.agent
        assert isinstance(agent, FinetuneAgent) and agent.bc_actor is not None
        rng = np.random.default_rng(1)
        o, g = rng.uniform(-2, 2, (512, 2)), rng.uniform(-2, 2, (512, 2))
        x = agent.inputs(o, g)
        with torch.no_grad():
            gap = (agent.actor(x) - agent.bc_actor(x)).abs().max().item()
        assert 0 < gap <= cfg.finetune.residual_bound + 1e-6  # it learned, within the bound
    finally:
        trainer.close()


def test_ibrl_acts_with_the_higher_rated_proposal(tmp_path: Path):
    cfg = finetune_config("ibrl")
    trainer = Trainer(cfg, make_point_reach, tmp_path, 0, point_reach_demos(10))
    try:
        agent = trainer.agent
        assert isinstance(agent, FinetuneAgent)
        agent.start_finetuning()
        assert agent.bc_actor is not None
        with torch.no_grad():  # make the RL actor differ from the clone
            for w in agent.actor.parameters():
                w.add_(0.5 * torch.randn_like(w))
        rng = np.random.default_rng(2)
        o, g = rng.uniform(-1, 1, (256, 2)), rng.uniform(-1, 1, (256, 2))
        x = agent.inputs(o, g)
        with torch.no_grad():
            a_bc, a_rl = agent.bc_actor(x), agent.actor(x)
            q_bc = agent.critic(x, a_bc).min(0).values
            q_rl = agent.critic(x, a_rl).min(0).values
        chosen = torch.as_tensor(agent.act(o, g))
        pick_rl = q_rl > q_bc
        assert 0 < int(pick_rl.sum()) < len(pick_rl)  # both proposals win somewhere
        torch.testing.assert_close(chosen[pick_rl], a_rl[pick_rl])
        torch.testing.assert_close(chosen[~pick_rl], a_bc[~pick_rl])
    finally:
        trainer.close()


@pytest.mark.parametrize("method", ["residual", "ibrl"])
def test_finetune_run_resumes_exactly(tmp_path: Path, method: str):
    cfg = finetune_config(method, epochs=3)
    demos = point_reach_demos(10)
    full = train(cfg, make_point_reach, tmp_path / "full", 3, demos, progress=False)
    two = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, epochs=2))
    train(two, make_point_reach, tmp_path / "part", 3, demos, progress=False)
    resumed = train(cfg, make_point_reach, tmp_path / "part", 3, demos, resume=True,
                    progress=False)  # fmt: skip
    for k in ("success_rate", "critic_loss", "q_mean", "env_steps"):
        assert resumed[0][k] == full[2][k], k


def test_normalizers_freeze_at_the_switch(tmp_path: Path):
    """The clone was fitted to the normalizer's statistics: after the switch they stay put."""
    cfg = finetune_config("awr", epochs=2)
    trainer = Trainer(cfg, make_point_reach, tmp_path, 0, point_reach_demos(10))
    try:
        trainer.run_epoch()  # epoch 0: cloning, statistics follow the new episodes
        agent = trainer.agent
        n0 = agent.o_norm.state_dict()["count"].copy()
        trainer.run_epoch()  # epoch 1: fine-tuning
        assert agent.normalizers_frozen
        np.testing.assert_array_equal(agent.o_norm.state_dict()["count"], n0)
    finally:
        trainer.close()


def test_awr_actor_moves_towards_buffer_actions_only(tmp_path: Path):
    """AWR regresses onto stored actions: with every stored action equal to c, the actor's
    output moves towards c, whatever the critics prefer elsewhere."""

    cfg = finetune_config("awr")
    cfg = dataclasses.replace(cfg, ddpg=dataclasses.replace(cfg.ddpg, action_l2=0.0))
    trainer = Trainer(cfg, make_point_reach, tmp_path, 0, point_reach_demos(4))
    try:
        agent = trainer.agent
        assert isinstance(agent, FinetuneAgent)
        agent.start_finetuning()
        rng = np.random.default_rng(0)
        o, g = rng.uniform(-1, 1, (128, 2)), rng.uniform(-1, 1, (128, 2))
        c = np.array([0.3, -0.4])
        batch = Batch(o, g, np.tile(c, (128, 1)), np.full(128, -1.0), o)
        before = np.abs(agent.act(o, g) - c).mean()
        for _ in range(200):
            agent.update(batch, None, rl=True)
        after = np.abs(agent.act(o, g) - c).mean()
        assert after < 0.5 * before, (before, after)
    finally:
        trainer.close()


def _awr_trained(folder: Path, batch: Batch, steps: int, **ddpg: float) -> Trainer:
    """A point-reach AWR agent switched to RL and updated ``steps`` times on ``batch``, with
    the given ``ddpg`` settings (the caller closes the trainer)."""
    cfg = finetune_config("awr")
    cfg = dataclasses.replace(cfg, ddpg=dataclasses.replace(cfg.ddpg, **ddpg))
    trainer = Trainer(cfg, make_point_reach, folder, 0, point_reach_demos(4))
    trainer.agent.start_finetuning()  # type: ignore[attr-defined]
    for _ in range(steps):
        trainer.agent.update(batch, None, rl=True)
    return trainer


def test_awr_action_penalty_shrinks_the_regressed_action(tmp_path: Path):
    """ddpg.action_l2 acts on the AWR loss too: the regression onto c lands nearer 0 with it."""
    rng = np.random.default_rng(0)
    o, g = rng.uniform(-1, 1, (128, 2)), rng.uniform(-1, 1, (128, 2))
    batch = Batch(o, g, np.tile([0.6, -0.6], (128, 1)), np.full(128, -1.0), o)
    size = {}
    for l2 in (0.0, 2.0):
        trainer = _awr_trained(tmp_path / str(l2), batch, 300, action_l2=l2)
        size[l2] = float(np.abs(trainer.agent.act(o, g)).mean())
        trainer.close()
    assert size[2.0] < 0.8 * size[0.0], size


def test_action_rate_term_makes_the_action_change_less_between_steps(tmp_path: Path):
    """ddpg.action_rate: AWR updates with the temporal term bring pi(o_next) closer to pi(o)
    than the same updates without it; a batch without o_next is refused."""
    rng = np.random.default_rng(0)
    o, g = rng.uniform(-1, 1, (128, 2)), rng.uniform(-1, 1, (128, 2))
    o_next = o + rng.uniform(-0.5, 0.5, (128, 2))
    a = rng.uniform(-1, 1, (128, 2))  # stored actions unrelated to the state: rough targets
    batch = Batch(o, g, a, np.full(128, -1.0), o_next, o_next=o_next)
    gaps = {}
    for weight in (0.0, 5.0):
        trainer = _awr_trained(tmp_path / str(weight), batch, 300, action_rate=weight)
        agent = trainer.agent
        gaps[weight] = float(np.abs(agent.act(o_next, g) - agent.act(o, g)).mean())
        if weight > 0:
            with pytest.raises(ValueError, match="next_obs=True"):
                for _ in range(2):  # TD3's delayed actor: every second update steps it
                    agent.update(Batch(o, g, a, np.full(128, -1.0), o_next), None, rl=True)
        trainer.close()
    assert gaps[5.0] < 0.5 * gaps[0.0], gaps


def test_demo_rows_keep_their_n_step_discount_and_mc_bound(tmp_path: Path):
    """Merging the replay and demonstration batches keeps every field: an n-step row must
    bootstrap with gamma^k and carry its Monte-Carlo bound (a merge that dropped them made the
    critic bootstrap n-step returns with a single gamma)."""

    rng = np.random.default_rng(0)

    def batch(n: int) -> Batch:
        return Batch(rng.normal(size=(n, 2)), rng.normal(size=(n, 2)), rng.normal(size=(n, 2)),
                     -np.ones(n), rng.normal(size=(n, 2)), np.full(n, 0.9**3),
                     np.full(n, -2.0))  # fmt: skip

    merged = batch(5).concat(batch(3))
    assert merged.discount is not None and merged.discount.shape == (8,)
    np.testing.assert_allclose(merged.discount, 0.9**3)
    assert merged.mc_return is not None and merged.mc_return.shape == (8,)
    plain = Batch(*(x[:3] for x in (merged.o, merged.g, merged.a, merged.r, merged.o2)))
    with pytest.raises(ValueError, match="only one has discount"):
        plain.concat(batch(2))
    # and the agent's update hands the merged n-step batch, discount included, to the critic
    cfg = finetune_config("awr")
    cfg = dataclasses.replace(cfg, finetune=dataclasses.replace(cfg.finetune, n_step=3))
    trainer = Trainer(cfg, make_point_reach, tmp_path, 0, point_reach_demos(4))
    try:
        agent = trainer.agent
        assert trainer.demo_buffer is not None
        seen = []
        step = agent._critic_step
        agent._critic_step = lambda b, x, a: (seen.append(b), step(b, x, a))[1]  # type: ignore
        replay = trainer._sample(trainer.demo_buffer, 16, 0.8)
        demo = trainer._sample(trainer.demo_buffer, 8, 0.0)
        agent.update(replay, demo, rl=False)
        assert seen[0].discount is not None and seen[0].discount.shape == (24,)
    finally:
        trainer.close()
