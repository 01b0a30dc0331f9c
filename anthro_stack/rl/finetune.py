r"""RL fine-tuning on top of a behaviour-cloned actor that cannot fall off the demonstrations.

:class:`FinetuneAgent` is :class:`~anthro_stack.rl.ddpg.DDPG` with TD3's critic (an ensemble
of ``critics`` Q-networks evaluated as one batched matmul, the minimum over them in the
target, target policy smoothing, optional LayerNorm) and, from the epoch the RL term starts
(:meth:`FinetuneAgent.start_finetuning`), one of two ways of keeping the cloned actor:

``ibrl`` (Hu et al. 2024, Imitation Bootstrapped RL)
    The cloned actor :math:`\pi_{BC}` is frozen and stays a *proposal*: acting and the TD
    target take whichever of :math:`\pi_{BC}(x)` and the RL actor's :math:`\pi(x)` the
    critic ensemble's minimum rates higher,

    .. math::
        a^*(x) = \arg\max_{a \in \{\pi_{BC}(x),\ \pi(x)\}} \min_k Q_k(x, a), \qquad
        y = r + \gamma \min_k Q'_k\big(x', a'^*(x')\big)

    (the target side uses the target networks and smoothed RL actions). The RL actor starts
    as a copy of the cloned one and follows :math:`\max \bar Q` alone.

``awr`` (advantage-weighted regression on buffer actions: AWAC, Nair et al. 2020; WGCSL,
Yang et al. 2022, for HER-relabelled goals)
    The actor only ever regresses onto actions that are in the buffers (demonstrations, its
    own exploration), each weighted by how much better the critics rate it than the actor's
    own action,

    .. math::
        A = \min_k Q_k(x, a) - \min_k Q_k(x, \pi(x)), \qquad
        w = \min\big(e^{A / (\tau\,\sigma_A)}, w_{max}\big) / \overline{w}, \qquad
        L_\pi = \overline{w\,\lVert \pi(x) - a \rVert^2}

    (:math:`\sigma_A` the batch's standard deviation of A, plus ``ddpg.action_l2`` times the
    mean squared action), so it can move towards better actions it has seen but never towards
    an action the critic merely over-rates.

``residual`` (Silver et al. 2018; Ankile et al. 2025)
    :math:`\pi(x) = \mathrm{clip}(\pi_{BC}(x) + \beta \tanh r_\theta(x), -1, 1)` with
    :math:`\pi_{BC}` frozen and the residual's last layer zero-initialised, so fine-tuning
    starts exactly at the cloned policy and can never move further than :math:`\beta`
    (action units) from it - the bound is also a safety knob on what RL may change.

Before the switch (pre-training and the BC-only epochs) the agent acts with its actor, like
:class:`DDPG`; the critic ensemble learns from the start. At the switch the observation and
goal normalizers freeze: the cloned actor was fitted to their statistics, and letting them
drift with new episodes degrades a frozen network (measured: a frozen clone at 0.90 eval
success fell to 0.50 after 5 epochs of drift, push seed 0).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import torch
from torch import nn

from anthro_stack.rl.config import DDPGConfig, DemoConfig, FinetuneConfig
from anthro_stack.rl.ddpg import DDPG, frozen
from anthro_stack.rl.her import Batch
from anthro_stack.rl.networks import Actor, CriticEnsemble, IBRLPolicy, ResidualPolicy


class FinetuneAgent(DDPG):
    """See the module docstring. ``ft`` selects the method and its settings."""

    def __init__(
        self,
        obs_size: int,
        goal_size: int,
        action_size: int,
        cfg: DDPGConfig,
        demo: DemoConfig,
        gamma: float,
        ft: FinetuneConfig,
    ) -> None:
        super().__init__(obs_size, goal_size, action_size, cfg, demo, gamma, ft.tau)
        self.ft = ft
        inp = obs_size + goal_size
        self.inp, self.action_size = inp, action_size
        # the single DDPG critic is replaced by the ensemble
        self.critic: CriticEnsemble = CriticEnsemble(  # type: ignore[assignment]
            ft.critics, inp, action_size, cfg.hidden, cfg.layers, ft.layer_norm
        )
        self.critic_target: CriticEnsemble = copy.deepcopy(self.critic)  # type: ignore[assignment]
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=cfg.lr_critic, fused=True)
        self.bc_actor: Actor | None = None
        self.finetuning = False
        self.critic_steps = 0
        self.noise_rng = torch.Generator().manual_seed(0)

    # --- the switch from cloning to RL -----------------------------------------------------
    def start_finetuning(self) -> None:
        """Freeze the current actor as the BC policy and build the RL part (module docstring)."""
        if self.finetuning:
            return
        bc = copy.deepcopy(self.actor)
        for w in bc.parameters():
            w.requires_grad_(False)
        self.bc_actor = bc
        if self.ft.method == "awr":
            params = self.actor.parameters()
        elif self.ft.method == "residual":
            residual = ResidualPolicy(
                bc, self.inp, self.action_size, self.cfg.hidden, self.cfg.layers,
                self.ft.residual_bound,
            )  # fmt: skip
            params = residual.residual.parameters()
            self.actor = residual  # type: ignore[assignment]
        else:  # ibrl: the RL actor starts as a copy of the cloned one
            params = self.actor.parameters()
        lr = self.demo.bc.rl_lr_actor or self.cfg.lr_actor
        self.actor_opt = torch.optim.Adam(params, lr=lr, fused=True)
        self.actor_target = copy.deepcopy(self.actor)
        self.finetuning = True

    @property
    def normalizers_frozen(self) -> bool:
        return self.finetuning

    # --- acting ------------------------------------------------------------------------------
    def policy(self) -> nn.Module:
        """The acting policy as one module: normalized input -> action in [-1, 1]."""
        if self.finetuning and self.ft.method == "ibrl":
            assert self.bc_actor is not None
            return IBRLPolicy(self.bc_actor, self.actor, self.critic)
        return self.actor

    # --- learning ----------------------------------------------------------------------------
    def _smoothed(self, a: torch.Tensor) -> torch.Tensor:
        if self.ft.target_noise == 0:
            return a
        noise = torch.randn(a.shape, generator=self.noise_rng) * self.ft.target_noise
        c = self.ft.target_noise_clip
        return torch.clamp(a + noise.clamp(-c, c), -1.0, 1.0)

    def _target_action(self, x2: torch.Tensor) -> torch.Tensor:
        a2 = self._smoothed(self.actor_target(x2))
        if self.finetuning and self.ft.method == "ibrl":
            assert self.bc_actor is not None
            a_bc = self.bc_actor(x2)
            q_rl = self.critic_target(x2, a2).min(dim=0).values
            q_bc = self.critic_target(x2, a_bc).min(dim=0).values
            a2 = torch.where((q_rl > q_bc).unsqueeze(-1), a2, a_bc)
        return a2

    def _critic_step(self, batch: Batch, x: torch.Tensor, a: torch.Tensor) -> tuple[float, float]:
        x2 = self.inputs(batch.o2, batch.g)
        with torch.no_grad():
            q2 = self.critic_target(x2, self._target_action(x2)).min(dim=0).values
            y = self.td_target(batch, q2)
        q = self.critic(x, a)  # (K, B)
        critic_loss = (q - y.unsqueeze(0)).pow(2).mean(dim=1).sum()
        self.optimizer_step(self.critic_opt, critic_loss)
        self.critic_steps += 1
        self.soft_update(self.critic, self.critic_target)
        return critic_loss.item() / self.ft.critics, q.mean().item()

    @torch.no_grad()
    def q_values(self, o: np.ndarray, g: np.ndarray, a: np.ndarray) -> np.ndarray:
        """The critics' minimum Q(o, g, a) (for calibration against returns)."""
        x = self.inputs(o, g)
        return self.critic(x, torch.as_tensor(a, dtype=torch.float32)).min(dim=0).values.numpy()

    def _update(self, batch: Batch, demo_batch: Batch | None, rl: bool) -> dict[str, float]:
        if rl and not self.finetuning:
            self.start_finetuning()
        if demo_batch is not None:
            batch = batch.concat(demo_batch)
        x = self.inputs(batch.o, batch.g)
        a = torch.as_tensor(batch.a, dtype=torch.float32)
        critic_loss, q_mean = self._critic_step(batch, x, a)
        out = {"critic_loss": critic_loss, "actor_loss": 0.0, "bc_loss": 0.0, "q_mean": q_mean}
        if self.finetuning and self.critic_steps % self.ft.policy_delay:
            return out  # TD3's delayed actor update
        pi = self.actor(x)
        actor_loss = torch.zeros(())
        if self.finetuning and self.ft.method == "awr":
            with torch.no_grad():
                adv = self.critic(x, a).min(dim=0).values - self.critic(x, pi).min(dim=0).values
                z = adv / (self.ft.awr_temperature * adv.std().clamp(min=1e-6))
                w = torch.exp(z.clamp(max=math.log(self.ft.awr_max_weight)))
                w = w / w.mean()
            actor_loss = (w * (pi - a).pow(2).sum(-1)).mean()
            actor_loss = actor_loss + self.cfg.action_l2 * pi.pow(2).mean()
        elif self.finetuning:
            with frozen(self.critic):
                q_pi = self.critic(x, pi).mean(dim=0)
            rl_loss = -q_pi.mean()
            if demo_batch is not None and self.demo.bc.q_normalize:
                rl_loss = rl_loss / q_pi.abs().mean().detach().clamp(min=1e-6)
            actor_loss = rl_loss + self.cfg.action_l2 * pi.pow(2).mean()
        bc_loss = torch.zeros(())
        if demo_batch is not None and (self.demo.bc.bc_weight > 0 or not self.finetuning):
            n = demo_batch.o.shape[0]
            bc_loss = (pi[-n:] - a[-n:]).pow(2).sum(-1).mean()
            weight = self.demo.bc.bc_weight if self.demo.bc.bc_weight > 0 else 1.0
            actor_loss = actor_loss + weight * bc_loss
        actor_loss = actor_loss + self.action_rate_loss(pi, batch)
        if actor_loss.requires_grad:
            self.optimizer_step(self.actor_opt, actor_loss)
            self.soft_update(self.actor, self.actor_target)
        out.update(actor_loss=actor_loss.item(), bc_loss=bc_loss.item())
        return out

    # --- persistence -------------------------------------------------------------------------
    def state_dict(self) -> dict[str, object]:
        state = super().state_dict()
        state["finetuning"] = torch.tensor(self.finetuning)
        state["critic_steps"] = torch.tensor(self.critic_steps)
        state["noise_rng"] = self.noise_rng.get_state()
        if self.bc_actor is not None:
            state["bc_actor"] = self.bc_actor.state_dict()
        return state

    def load_state_dict(self, state: dict[str, object]) -> None:
        if bool(state.get("finetuning", False)) and not self.finetuning:
            self.start_finetuning()  # build the modules of the saved shape, then load them
        if self.bc_actor is not None and "bc_actor" in state:
            self.bc_actor.load_state_dict(state["bc_actor"])  # type: ignore[arg-type]
        super().load_state_dict(state)
        self.critic_steps = int(state.get("critic_steps", 0))  # type: ignore[call-overload]
        if "noise_rng" in state:
            self.noise_rng.set_state(state["noise_rng"])  # type: ignore[arg-type]
