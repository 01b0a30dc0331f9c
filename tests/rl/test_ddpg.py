"""The learner and its acting half: the discount's one home, GoalPolicy views and snapshots,
and a checkpoint's acting policy rebuilt without the learner."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest
import torch

from anthro_stack.rl.config import DDPGConfig, DemoConfig, FinetuneConfig, TrainConfig, discount
from anthro_stack.rl.ddpg import DDPG
from anthro_stack.rl.finetune import FinetuneAgent
from anthro_stack.rl.her import Batch
from anthro_stack.rl.policy import policy_from_checkpoint


def test_the_learner_needs_a_discount_and_the_discount_has_one_home():
    with pytest.raises(ValueError, match="gamma"):
        DDPG(3, 3, 4, DDPGConfig(), DemoConfig(), 1.0)
    assert discount(DDPGConfig(gamma=0.0), 150) == pytest.approx(1 - 1 / 150)
    assert discount(DDPGConfig(gamma=0.98), 150) == 0.98


def _fed(agent: DDPG, rng: np.random.Generator) -> DDPG:
    agent.o_norm.update(rng.normal(size=(50, 3)))
    agent.g_norm.update(rng.normal(size=(50, 3)))
    return agent


def test_acting_policy_is_a_view_and_a_snapshot_is_independent():
    rng = np.random.default_rng(0)
    agent = _fed(DDPG(3, 3, 4, DDPGConfig(), DemoConfig(), 0.98), rng)
    o, g = rng.normal(size=3), rng.normal(size=3)
    view, snap = agent.acting_policy(), agent.acting_policy().snapshot()
    np.testing.assert_array_equal(view.act(o, g), agent.act(o, g))
    np.testing.assert_array_equal(snap.act(o, g), agent.act(o, g))
    with torch.no_grad():
        for w in agent.actor.parameters():
            w.add_(0.5)
    assert not np.allclose(snap.act(o, g), agent.act(o, g))  # the snapshot kept its weights
    np.testing.assert_array_equal(view.act(o, g), agent.act(o, g))  # the view follows
    batch = rng.normal(size=(5, 3))
    assert agent.act(batch, batch).shape == (5, 4)


@pytest.mark.parametrize("method", ["none", "awr", "residual", "ibrl"])
def test_a_checkpoint_acts_the_same_rebuilt_without_the_learner(method):
    rng = np.random.default_rng(1)
    cfg = TrainConfig()
    cfg = dataclasses.replace(
        cfg,
        ddpg=dataclasses.replace(cfg.ddpg, hidden=32, layers=2),
        demo=dataclasses.replace(cfg.demo, mode="bc"),
        finetune=dataclasses.replace(FinetuneConfig(), method=method),
    )
    if method == "none":
        agent: DDPG = DDPG(3, 3, 4, cfg.ddpg, cfg.demo, 0.98)
    else:
        agent = FinetuneAgent(3, 3, 4, cfg.ddpg, cfg.demo, 0.98, cfg.finetune)
        agent.start_finetuning()
        with torch.no_grad():  # move the RL part away from the clone
            for w in agent.actor.parameters():
                if w.requires_grad:
                    w.add_(0.1 * torch.randn_like(w))
    _fed(agent, rng)
    policy, net = policy_from_checkpoint(cfg, (3, 3, 4), agent.state_dict(), 1)
    assert net["kind"] == {"none": "mlp", "awr": "mlp"}.get(method, method)
    x = rng.normal(size=(8, 3))
    np.testing.assert_allclose(policy.act(x, x), agent.act(x, x), atol=1e-6)


def test_the_collector_never_sees_a_learner():
    """Episode collection runs a GoalPolicy: ``rl/collector.py`` imports neither the DDPG
    learner nor the fine-tuning agent."""
    import anthro_stack.rl.collector as collector

    tree = ast.parse(Path(collector.__file__).read_text())
    imported = {
        node.module
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and node.module is not None
    }
    assert not imported & {"anthro_stack.rl.ddpg", "anthro_stack.rl.finetune"}


@pytest.mark.parametrize("precision", ["fp32", "bf16"])
def test_the_q_filter_reads_the_critic_after_its_step(precision):
    """In one update the critic steps first, then the actor's Q-filter compares Q(demo action)
    with Q(actor's action) on the stepped critic, in bf16 as in fp32 (autocast caches a
    weight's cast for its whole context; the step must not leave a stale one behind)."""
    from anthro_stack.rl.her import Batch

    rng = np.random.default_rng(3)
    bc = dataclasses.replace(DemoConfig().bc, q_filter=True, q_normalize=False, bc_weight=1.0)
    demo_cfg = dataclasses.replace(DemoConfig(), bc=bc)
    # a large critic step, so the masks of the critic before and after it differ
    cfg = DDPGConfig(precision=precision, hidden=32, layers=2, lr_critic=0.3)
    agent = _fed(DDPG(3, 3, 4, cfg, demo_cfg, 0.98), rng)

    def batch(n: int) -> Batch:
        return Batch(rng.normal(size=(n, 3)), rng.normal(size=(n, 3)),
                     rng.uniform(-1, 1, (n, 4)), -rng.integers(0, 2, n).astype(float),
                     rng.normal(size=(n, 3)))  # fmt: skip

    b, demo = batch(64), batch(64)
    before = {k: v.clone() for k, v in agent.critic.state_dict().items()}
    x_d = agent.inputs(demo.o, demo.g)
    a_d = torch.as_tensor(demo.a, dtype=torch.float32)
    with torch.no_grad(), agent.autocast():
        pi_d = agent.actor(x_d)  # the actor steps last: this is its output during the update
    stats = agent.update(b, demo)

    def bc_loss() -> float:
        with torch.no_grad(), agent.autocast():
            mask = (agent.critic(x_d, a_d) > agent.critic(x_d, pi_d)).float()
        return float((mask * (pi_d - a_d).pow(2).sum(-1)).sum() / len(a_d))

    assert stats["bc_loss"] == pytest.approx(bc_loss(), rel=1e-5)
    agent.critic.load_state_dict(before)  # the mask of the critic before its step differs
    assert stats["bc_loss"] != pytest.approx(bc_loss(), rel=1e-5)


def test_a_clip_mode_checkpoint_rebuilds_bounded_from_its_metadata():
    """In clip mode the policy's metadata holds the bound of the checkpoint's last epoch, and
    a module built from that metadata alone (what export and the runtime do) acts as the
    trained, bounded actor did."""
    from anthro_stack.config import ClipSchedule
    from anthro_stack.rl.policy import build_policy_module

    rng = np.random.default_rng(2)
    cfg = dataclasses.replace(
        TrainConfig(),
        ddpg=dataclasses.replace(TrainConfig().ddpg, hidden=32, layers=2),
        schedule=ClipSchedule((0.5, 0.1), (0, 3), mode="clip"),
    )
    agent = _fed(DDPG(3, 3, 4, cfg.ddpg, cfg.demo, 0.98), rng)
    with torch.no_grad():
        agent.actor.net[-1].weight.mul_(50.0)  # outputs far beyond the bound
    agent.set_action_limit(0.1)  # the limit of epoch 3, the checkpoint's last
    policy, net = policy_from_checkpoint(cfg, (3, 3, 4), agent.state_dict(), 4)
    assert net["action_limit"] == 0.1
    x = rng.normal(size=(16, 3))
    np.testing.assert_allclose(policy.act(x, x), agent.act(x, x), atol=1e-6)
    assert np.abs(policy.act(x, x)).max() <= 0.1 + 1e-7
    rebuilt = build_policy_module(net)
    rebuilt.load_state_dict(agent.actor.state_dict())
    with torch.no_grad():
        inputs = agent.inputs(x, x)
        np.testing.assert_allclose(rebuilt(inputs).numpy(), agent.act(x, x), atol=1e-6)


def _batch(rng: np.random.Generator, n: int, discount: np.ndarray | None = None) -> Batch:
    return Batch(
        o=rng.normal(size=(n, 3)), g=rng.normal(size=(n, 3)), a=rng.uniform(-1, 1, (n, 4)),
        r=-np.ones(n), o2=rng.normal(size=(n, 3)), discount=discount,
    )  # fmt: skip


def test_plain_ddpg_with_tau_moves_its_targets_every_step_and_not_per_update():
    rng = np.random.default_rng(1)
    agent = _fed(DDPG(3, 3, 4, DDPGConfig(), DemoConfig(), 0.98, tau=0.005), rng)
    before = [w.clone() for w in agent.critic_target.parameters()]
    agent.update(_batch(rng, 16))
    moved = [w.clone() for w in agent.critic_target.parameters()]
    assert any(not torch.equal(b, m) for b, m in zip(before, moved, strict=True))
    # exactly one lerp at tau towards the stepped critic
    for b, m, w in zip(before, moved, agent.critic.parameters(), strict=True):
        torch.testing.assert_close(m, b + 0.005 * (w.detach() - b))
    agent.update_targets()  # the per-update Polyak step is off at tau > 0
    for m, w in zip(moved, agent.critic_target.parameters(), strict=True):
        assert torch.equal(m, w)


def test_the_td_target_bootstraps_an_n_step_row_with_its_own_discount():
    rng = np.random.default_rng(2)
    agent = DDPG(3, 3, 4, DDPGConfig(), DemoConfig(), 0.9)
    q_next = torch.full((4,), -2.0)
    one = agent.td_target(_batch(rng, 4), q_next)
    torch.testing.assert_close(one, torch.full((4,), -1.0 - 0.9 * 2.0))
    three = agent.td_target(_batch(rng, 4, discount=np.full(4, 0.9**3)), q_next)
    torch.testing.assert_close(three, torch.full((4,), -1.0 - 0.9**3 * 2.0))
