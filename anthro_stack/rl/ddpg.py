r"""DDPG for goal-conditioned tasks (HER reference settings), read top to bottom.

Actor :math:`\pi(o, g) = L \tanh(z / L) \in [-L, L]^4` (:class:`~anthro_stack.rl.networks.
Actor`: :math:`L = 1` in scale mode, the clip limit in force in clip mode), critic
:math:`Q(o, g, a)`, both MLPs on the normalized, clipped ``[o, g]``. One gradient step on a
batch (o, g, a, r, o'):

.. math::
    y = \mathrm{clip}\big(r + \gamma Q'(o', g, \pi'(o', g)),\ -1/(1-\gamma),\ 0\big)

    L_Q = \mathrm{mean}(Q(o, g, a) - y)^2, \qquad
    L_\pi = -\mathrm{mean}\, Q(o, g, \pi(o, g)) + \lambda\, \mathrm{mean}\, (\pi(o, g) / L)^2
            \ [+ \text{BC term on demonstrations}]
            \ [+ \lambda_T\, \mathrm{mean} \lVert \pi(o_{t+1}, g) - \pi(o_t, g) \rVert^2]

The last term (``ddpg.action_rate`` = :math:`\lambda_T`, CAPS's temporal smoothness) is in
every actor loss when it is on, behaviour cloning included.

With demonstrations and ``demo.bc.q_normalize``, the Q term is divided by the batch's mean
:math:`|Q|` (TD3+BC), so the BC weight is a fixed balance against it.

Episodes are truncated, never terminated, so there is no terminal mask. Target networks follow
by Polyak averaging after each update (``ddpg.polyak``), or after every gradient step with
``finetune.tau`` > 0. With ``finetune.n_step`` > 1 the batch carries n-step rewards and each
row's discount :math:`\gamma^n` (:mod:`anthro_stack.rl.her`), which replaces :math:`\gamma`
in :math:`y`.
"""

from __future__ import annotations

import contextlib
import copy
import warnings
from collections.abc import Iterator

import numpy as np
import torch
from torch import nn

from anthro_stack.rl.config import DDPGConfig, DemoConfig
from anthro_stack.rl.her import Batch
from anthro_stack.rl.networks import Actor, Critic
from anthro_stack.rl.normalizer import Normalizer
from anthro_stack.rl.policy import GoalPolicy, policy_inputs


def cpu_bf16_flags() -> list[str]:
    """The CPU's bf16 matrix features this machine reports (Linux ``/proc/cpuinfo``)."""
    try:
        with open("/proc/cpuinfo") as f:
            lines = [line for line in f if line.startswith("flags")]
        flags = lines[0].split(":", 1)[1].split() if lines else []
    except OSError:
        return []
    return sorted(set(flags) & {"amx_bf16", "avx512_bf16"})


def resolve_precision(precision: str) -> str:
    """``"auto"`` -> ``"bf16"`` where the CPU has bf16 matrix units, else ``"fp32"``. An
    explicit ``"bf16"`` on a CPU without them is kept, with a warning: torch then emulates the
    bf16 products (many times slower than fp32 on an AVX2-only CPU)."""
    if precision == "auto":
        return "bf16" if cpu_bf16_flags() else "fp32"
    if precision == "bf16" and not cpu_bf16_flags():
        warnings.warn(
            "ddpg.precision='bf16' on a CPU without bf16 matrix units (amx_bf16, avx512_bf16): "
            "torch emulates them, many times slower than fp32; 'auto' picks fp32 here",
            RuntimeWarning,
            stacklevel=2,
        )
    return precision


@contextlib.contextmanager
def frozen(net: nn.Module) -> Iterator[None]:
    """No weight gradients for ``net`` inside the block (input gradients still flow)."""
    params = [w for w in net.parameters() if w.requires_grad]
    for w in params:
        w.requires_grad_(False)
    try:
        yield
    finally:
        for w in params:
            w.requires_grad_(True)


class DDPG:
    """The learner: networks, targets, optimizers and normalizers of one agent, and its
    discount ``gamma`` (:func:`anthro_stack.rl.config.discount`); ``tau`` > 0 moves the
    targets after every gradient step instead of once per update (``finetune.tau``).

    What acts is :meth:`acting_policy` (:class:`~anthro_stack.rl.policy.GoalPolicy`, a view
    of the policy module and the normalizers); collector workers and export use that alone.
    """

    def __init__(
        self,
        obs_size: int,
        goal_size: int,
        action_size: int,
        cfg: DDPGConfig,
        demo: DemoConfig,
        gamma: float,
        tau: float = 0.0,
    ) -> None:
        if not 0.0 < gamma < 1.0:
            raise ValueError(f"gamma must be in (0, 1), got {gamma}")
        self.cfg, self.demo = cfg, demo
        self.gamma, self.tau = float(gamma), float(tau)
        inp = obs_size + goal_size
        self.actor = Actor(inp, action_size, cfg.hidden, cfg.layers)
        self.critic = Critic(inp, action_size, cfg.hidden, cfg.layers)
        self.actor_target = copy.deepcopy(self.actor)
        self.critic_target = copy.deepcopy(self.critic)
        # Adam's fused kernel: one pass over all of a network's tensors instead of ~10 small
        # ops per tensor, ~1.4 ms less per update here (same algorithm; the last bit of
        # rounding may differ from the per-tensor loop).
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=cfg.lr_actor, fused=True)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=cfg.lr_critic, fused=True)
        self.o_norm = Normalizer(obs_size, cfg.clip_norm)
        self.g_norm = Normalizer(goal_size, cfg.clip_norm)
        #: the numerics the gradient steps run in ("fp32" or "bf16"; ddpg.precision resolved)
        self.precision = resolve_precision(cfg.precision)

    def autocast(self) -> contextlib.AbstractContextManager[object]:
        """bf16 autocast for a gradient step when ``precision`` says so (acting stays fp32)."""
        if self.precision == "bf16":
            return torch.autocast("cpu", dtype=torch.bfloat16)
        return contextlib.nullcontext()

    def optimizer_step(self, opt: torch.optim.Optimizer, loss: torch.Tensor) -> None:
        """``loss``'s gradient step with ``opt``. Under bf16 it also drops autocast's cached
        casts: autocast keeps one bf16 copy of each trainable weight for the rest of its
        context, so a later pass of the same update (the Q-filter's, AWR's advantages) would
        otherwise read the weights from before this step, which fp32 never does."""
        opt.zero_grad()
        loss.backward()
        opt.step()
        if self.precision == "bf16":
            torch.clear_autocast_cache()

    @property
    def normalizers_frozen(self) -> bool:
        """True once the input statistics must stay as they are (a frozen network reads them);
        plain DDPG keeps updating them with every stored episode."""
        return False

    def inputs(self, o: np.ndarray, g: np.ndarray) -> torch.Tensor:
        return policy_inputs(o, g, self.o_norm, self.g_norm, self.cfg.clip_obs)

    def policy(self) -> nn.Module:
        """The acting module: normalized input -> action in [-1, 1] (here: the actor)."""
        return self.actor

    def set_action_limit(self, limit: float) -> None:
        """The bound of the actor and its target (:class:`~anthro_stack.rl.networks.Actor`):
        the clip limit in force in clip mode, 1 in scale mode."""
        for net in (self.actor, self.actor_target):
            net.set_limit(limit)

    def acting_policy(self) -> GoalPolicy:
        """A live view of what acts: :meth:`policy` and the normalizers."""
        return GoalPolicy(self.policy(), self.o_norm, self.g_norm, self.cfg.clip_obs)

    def act(self, o: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Deterministic action for one observation/goal (or a batch)."""
        return self.acting_policy().act(o, g)

    def action_rate_loss(self, pi: torch.Tensor, batch: Batch) -> torch.Tensor:
        """``ddpg.action_rate`` x mean |pi(o_next, g) - pi(o, g)|^2 (module docstring); ``pi``
        is the actor's output on the batch's ``(o, g)``. Zero when the weight is 0."""
        w = self.cfg.action_rate
        if w == 0:
            return torch.zeros(())
        if batch.o_next is None:
            raise ValueError("ddpg.action_rate > 0 needs batches sampled with next_obs=True")
        pi_next = self.actor(self.inputs(batch.o_next, batch.g))
        return w * (pi_next - pi).pow(2).sum(-1).mean()

    def update(
        self, batch: Batch, demo_batch: Batch | None = None, rl: bool = True
    ) -> dict[str, float]:
        """One gradient step for critic and actor; returns losses and the mean Q.

        ``rl=False`` (with demonstrations): the actor follows only the BC loss while the critic
        learns, so a pre-trained actor is not steered by a critic that has not seen its own
        episodes yet."""
        with self.autocast():
            return self._update(batch, demo_batch, rl)

    def _update(self, batch: Batch, demo_batch: Batch | None, rl: bool) -> dict[str, float]:
        if demo_batch is not None:
            batch = batch.concat(demo_batch)
        x = self.inputs(batch.o, batch.g)
        a = torch.as_tensor(batch.a, dtype=torch.float32)
        critic_loss, q_mean = self._critic_step(batch, x, a)
        # --- actor: follow the critic, small actions; BC on demos with the Q-filter ---
        pi = self.actor(x)
        # The critic is frozen for the actor's pass: its weight gradients would be thrown away
        # (the critic has already stepped), and skipping them saves ~1/6 of the update.
        actor_loss = torch.zeros(())
        if rl or demo_batch is None:
            # The action penalty belongs to the RL objective: alone (BC-only epochs) it would
            # shrink the actions on every non-demonstration state.
            with frozen(self.critic):
                q_pi = self.critic(x, pi)
            rl_loss = -q_pi.mean()
            if demo_batch is not None and self.demo.bc.q_normalize:
                # TD3+BC's scaling: the Q term divided by the batch's mean |Q| (no gradient),
                # so bc_weight sets the balance whatever the scale of the returns.
                rl_loss = rl_loss / q_pi.abs().mean().detach().clamp(min=1e-6)
            # the penalty on the executed action as a share of its bound (HER's (pi / max_u)^2)
            actor_loss = rl_loss + self.cfg.action_l2 * (pi / self.actor.limit).pow(2).mean()
        bc_loss = torch.zeros(())
        if demo_batch is not None:
            n = demo_batch.o.shape[0]
            pi_d, a_d, x_d = pi[-n:], a[-n:], x[-n:]
            mask = torch.ones(n)
            if self.demo.bc.q_filter:
                with torch.no_grad():
                    mask = (self.critic(x_d, a_d) > self.critic(x_d, pi_d)).float()
            bc_loss = (mask * (pi_d - a_d).pow(2).sum(-1)).sum() / n
            actor_loss = actor_loss + self.demo.bc.bc_weight * bc_loss
        actor_loss = actor_loss + self.action_rate_loss(pi, batch)
        self.optimizer_step(self.actor_opt, actor_loss)
        self.soft_update(self.actor, self.actor_target)
        return {
            "critic_loss": critic_loss,
            "actor_loss": actor_loss.item(),
            "bc_loss": bc_loss.item(),
            "q_mean": q_mean,
        }

    def update_critic(self, batch: Batch) -> dict[str, float]:
        """One critic-only gradient step (policy evaluation of the current actor)."""
        x = self.inputs(batch.o, batch.g)
        with self.autocast():
            critic_loss, q_mean = self._critic_step(
                batch, x, torch.as_tensor(batch.a, dtype=torch.float32)
            )
        return {"critic_loss": critic_loss, "q_mean": q_mean}

    def behaviour_cloning_step(self, batch: Batch) -> float:
        """One actor step on the plain BC loss ``mean |pi(o, g) - a|^2`` (pre-training), plus
        the action-rate term when it is on; returns the BC loss."""
        with self.autocast():
            pi = self.actor(self.inputs(batch.o, batch.g))
            loss = (pi - torch.as_tensor(batch.a, dtype=torch.float32)).pow(2).sum(-1).mean()
            total = loss + self.action_rate_loss(pi, batch)
        self.optimizer_step(self.actor_opt, total)
        return loss.item()

    def _critic_step(self, batch: Batch, x: torch.Tensor, a: torch.Tensor) -> tuple[float, float]:
        """Critic regression on the Bellman target, clipped to the return range of a -1/0
        reward; returns (loss, mean Q)."""
        x2 = self.inputs(batch.o2, batch.g)
        with torch.no_grad():
            y = self.td_target(batch, self.critic_target(x2, self.actor_target(x2)))
        q = self.critic(x, a)
        critic_loss = (q - y).pow(2).mean()
        self.optimizer_step(self.critic_opt, critic_loss)
        self.soft_update(self.critic, self.critic_target)
        return critic_loss.item(), q.mean().item()

    def td_target(self, batch: Batch, q_next: torch.Tensor) -> torch.Tensor:
        """``r + gamma^n Q'(o', g, a')`` clipped to the return range of a -1/0 reward (``gamma``
        for a 1-step row), raised to the stored episode's return where the batch has one
        (``finetune.mc_lower_bound``)."""
        r = torch.as_tensor(batch.r, dtype=torch.float32)
        disc = (
            self.gamma
            if batch.discount is None
            else torch.as_tensor(batch.discount, dtype=torch.float32)
        )
        y = (r + disc * q_next).clamp(-1.0 / (1.0 - self.gamma), 0.0)
        if batch.mc_return is not None:
            mc = torch.as_tensor(batch.mc_return, dtype=torch.float32)
            y = torch.where(torch.isnan(mc), y, torch.maximum(y, mc))
        return y

    @torch.no_grad()
    def soft_update(self, net: nn.Module, target: nn.Module) -> None:
        """``target <- (1 - tau) target + tau net`` after a gradient step (nothing at tau 0)."""
        if self.tau == 0:
            return
        for w, wt in zip(net.parameters(), target.parameters(), strict=True):
            wt.lerp_(w, self.tau)

    @torch.no_grad()
    def q_values(self, o: np.ndarray, g: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Q(o, g, a) (for calibration against returns)."""
        return self.critic(self.inputs(o, g), torch.as_tensor(a, dtype=torch.float32)).numpy()

    @torch.no_grad()
    def sync_targets(self) -> None:
        """Copy the main networks into the targets (after pre-training the actor)."""
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic_target.load_state_dict(self.critic.state_dict())

    @torch.no_grad()
    def update_targets(self) -> None:
        """Polyak averaging once per update (``ddpg.polyak``), unless ``tau`` moves the
        targets every step."""
        if self.tau > 0:
            return
        p = self.cfg.polyak
        for net, tgt in ((self.actor, self.actor_target), (self.critic, self.critic_target)):
            for w, wt in zip(net.parameters(), tgt.parameters(), strict=True):
                wt.mul_(p).add_((1.0 - p) * w)

    # --- persistence ------------------------------------------------------------------------
    def state_dict(self) -> dict[str, object]:
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            "actor_target": self.actor_target.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
            "o_norm": {k: torch.as_tensor(v) for k, v in self.o_norm.state_dict().items()},
            "g_norm": {k: torch.as_tensor(v) for k, v in self.g_norm.state_dict().items()},
        }

    def load_state_dict(self, state: dict[str, object]) -> None:
        for name in ("actor", "critic", "actor_target", "critic_target", "actor_opt", "critic_opt"):
            getattr(self, name).load_state_dict(state[name])
        for name in ("o_norm", "g_norm"):
            sd = state[name]
            assert isinstance(sd, dict)
            getattr(self, name).load_state_dict({k: v.numpy() for k, v in sd.items()})
