"""The agents' network modules: ``nn.Module`` subclasses, no learner, optimizer or config.

:class:`Actor` and :class:`Critic` are the DDPG networks (:mod:`anthro_stack.rl.ddpg`);
:class:`CriticEnsemble`, :class:`ResidualPolicy` and :class:`IBRLPolicy` are the fine-tuning
methods' (:mod:`anthro_stack.rl.finetune`). The learners, the acting policy
(:mod:`anthro_stack.rl.policy`) and export build them from here.
"""

from __future__ import annotations

import itertools
import math

import torch
from torch import nn
from torch.nn import functional as F


def mlp(inp: int, out: int, hidden: int, layers: int) -> nn.Sequential:
    mods: list[nn.Module] = []
    size = inp
    for _ in range(layers):
        mods += [nn.Linear(size, hidden), nn.ReLU()]
        size = hidden
    mods.append(nn.Linear(size, out))
    return nn.Sequential(*mods)


class Actor(nn.Module):
    r"""pi(x) = L tanh(MLP(x) / L); x = normalized [o, g].

    ``L`` (:attr:`limit`, 1 unless :meth:`set_limit` changes it) bounds the output: with the
    default it is the plain tanh actor in [-1, 1] (``schedule.mode = "scale"``). In clip mode
    the trainer sets ``L`` to the clip limit in force [m per step], so the actor's output is
    the executed motion itself: a soft clip that is the identity for small motions (they keep
    their meaning in metres when the limit narrows) and never leaves [-L, L], so the critic is
    only asked about actions the buffer can hold, and the gradient never vanishes at the limit
    as a hard clip's would.
    """

    limit: torch.Tensor

    def __init__(self, inp: int, act: int, hidden: int, layers: int) -> None:
        super().__init__()
        self.net = mlp(inp, act, hidden, layers)
        # not saved: the schedule holds the limit, the trainer and export set it from there
        self.register_buffer("limit", torch.ones(()), persistent=False)

    def set_limit(self, limit: float) -> None:
        if not 0.0 < limit <= 1.0:
            raise ValueError(f"actor limit={limit}; valid: (0, 1]")
        self.limit.fill_(float(limit))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        z = self.net(x).float()  # fp32 out also under bf16 autocast
        return self.limit * torch.tanh(z / self.limit)


class Critic(nn.Module):
    """Q(x, a) = MLP([x, a])."""

    def __init__(self, inp: int, act: int, hidden: int, layers: int) -> None:
        super().__init__()
        self.net = mlp(inp + act, 1, hidden, layers)

    def forward(self, x: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([x, a.to(x.dtype)], dim=-1)).squeeze(-1).float()


class EnsembleLinear(nn.Module):
    """K independent linear layers applied as one batched matmul: (K, B, i) -> (K, B, o)."""

    def __init__(self, k: int, inp: int, out: int) -> None:
        super().__init__()
        bound = 1.0 / math.sqrt(inp)  # nn.Linear's default init, per member
        self.weight = nn.Parameter(torch.empty(k, inp, out).uniform_(-bound, bound))
        self.bias = nn.Parameter(torch.empty(k, 1, out).uniform_(-bound, bound))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.baddbmm(self.bias, x, self.weight)


class CriticEnsemble(nn.Module):
    """Q_k(x, a) for k = 1..K: K MLPs ([x, a] -> hidden -> ... -> 1), LayerNorm optional.

    ``forward`` returns shape (K, B)."""

    def __init__(self, k: int, inp: int, act: int, hidden: int, layers: int, layer_norm: bool):
        super().__init__()
        self.k = k
        sizes = [inp + act] + [hidden] * layers
        self.layers = nn.ModuleList(EnsembleLinear(k, a, b) for a, b in itertools.pairwise(sizes))
        self.norms = nn.ModuleList(
            nn.LayerNorm(hidden) if layer_norm else nn.Identity() for _ in range(layers)
        )
        self.head = EnsembleLinear(k, hidden, 1)

    def forward(self, x: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
        h = torch.cat([x, a], dim=-1)
        h = h.unsqueeze(0).expand(self.k, -1, -1) if h.dim() == 2 else h
        for layer, norm in zip(self.layers, self.norms, strict=True):
            h = F.relu(norm(layer(h)))
        return self.head(h).squeeze(-1).float()  # fp32 out also under bf16 autocast


class ResidualPolicy(nn.Module):
    """clip(pi_BC(x) + bound * tanh(r(x)), -1, 1), r zero at initialisation."""

    def __init__(self, bc: Actor, inp: int, act: int, hidden: int, layers: int, bound: float):
        super().__init__()
        self.bc = bc
        self.residual = Actor(inp, act, hidden, layers)
        last = self.residual.net[-1]
        assert isinstance(last, nn.Linear)
        nn.init.zeros_(last.weight)
        nn.init.zeros_(last.bias)
        self.bound = float(bound)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        base = self.bc(x).detach()  # frozen: no gradient into the cloned actor
        return torch.clamp(base + self.bound * self.residual(x), -1.0, 1.0)


class IBRLPolicy(nn.Module):
    """The acting rule of IBRL as one module (for acting and export): whichever of the frozen
    BC action and the RL action the ensemble's minimum Q rates higher."""

    def __init__(self, bc: Actor, rl: nn.Module, critic: CriticEnsemble) -> None:
        super().__init__()
        self.bc, self.rl, self.critic = bc, rl, critic

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        a_bc, a_rl = self.bc(x), self.rl(x)
        q_bc = self.critic(x, a_bc).min(dim=0).values
        q_rl = self.critic(x, a_rl).min(dim=0).values
        return torch.where((q_rl > q_bc).unsqueeze(-1), a_rl, a_bc)
