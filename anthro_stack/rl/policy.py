"""The acting half of an agent: a policy module and the input normalizers it reads.

What a collector worker, an evaluation and export need, and nothing a learner owns: no critic
targets, optimizers or discount. :class:`GoalPolicy` maps a raw (observation, goal) to an action
in [-1, 1]; :func:`policy_from_checkpoint` rebuilds one from a training checkpoint without
building the learner (the network shapes come from the run's config).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from anthro_stack.rl.config import TrainConfig
from anthro_stack.rl.networks import Actor, CriticEnsemble, IBRLPolicy, ResidualPolicy
from anthro_stack.rl.normalizer import Normalizer

#: how a fine-tuning method acts once it is on (``network.kind`` in a policy's metadata); AWR
#: fine-tunes the plain actor
NETWORK_KINDS = ("mlp", "residual", "ibrl")


def policy_inputs(
    o: np.ndarray, g: np.ndarray, o_norm: Normalizer, g_norm: Normalizer, clip_obs: float
) -> torch.Tensor:
    """The networks' input: [o, g] clipped to +-``clip_obs``, normalized (and clipped)."""
    o = np.clip(o, -clip_obs, clip_obs)
    g = np.clip(g, -clip_obs, clip_obs)
    x = np.concatenate([o_norm.normalize(o), g_norm.normalize(g)], axis=-1)
    return torch.as_tensor(x, dtype=torch.float32)


@dataclass
class GoalPolicy:
    """``module`` (normalized [o, g] -> action in [-1, 1]) with its normalizers.

    A live view of a learner's networks when the learner hands it out
    (:meth:`anthro_stack.rl.ddpg.DDPG.acting_policy`); :meth:`snapshot` makes an independent,
    picklable copy (what a collector worker receives).
    """

    module: nn.Module
    o_norm: Normalizer
    g_norm: Normalizer
    clip_obs: float

    def inputs(self, o: np.ndarray, g: np.ndarray) -> torch.Tensor:
        return policy_inputs(o, g, self.o_norm, self.g_norm, self.clip_obs)

    @torch.no_grad()
    def act(self, o: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Deterministic action for one observation/goal (or a batch of them)."""
        x = self.inputs(o, g)
        single = x.dim() == 1
        a = self.module(x.unsqueeze(0) if single else x)
        return (a[0] if single else a).numpy()

    def snapshot(self) -> GoalPolicy:
        """An independent copy (weights and statistics), detached from any learner."""
        return GoalPolicy(
            copy.deepcopy(self.module),
            copy.deepcopy(self.o_norm),
            copy.deepcopy(self.g_norm),
            self.clip_obs,
        )


def network_metadata(
    cfg: TrainConfig, input_size: int, action_size: int, finetuning: bool
) -> dict[str, Any]:
    """The acting module's description (``network`` in a policy's metadata): its kind and
    shapes, from the run's config and whether fine-tuning had switched on."""
    net: dict[str, Any] = {"kind": "mlp"}
    ft = cfg.finetune
    if finetuning and ft.method in ("residual", "ibrl"):
        net["kind"] = ft.method
        if ft.method == "residual":
            net["residual_bound"] = ft.residual_bound
        else:
            net.update(critics=ft.critics, layer_norm=ft.layer_norm)
    net.update(
        input_size=input_size,
        action_size=action_size,
        hidden=cfg.ddpg.hidden,
        layers=cfg.ddpg.layers,
    )
    return net


def build_policy_module(net: dict[str, Any]) -> nn.Module:
    """The acting module described by ``network`` metadata (weights not loaded).

    ``net["kind"]``: ``"mlp"`` (the DDPG actor; the default for older policies; with
    ``net["action_limit"]`` the clip-mode actor bounded by that limit [m per step]),
    ``"residual"`` (frozen cloned actor + bounded residual) or ``"ibrl"`` (cloned actor, RL
    actor and the critic ensemble that chooses between them)."""
    kind = net.get("kind", "mlp")
    n_in, n_act = net["input_size"], net["action_size"]
    hidden, layers = net["hidden"], net["layers"]
    if kind == "mlp":
        actor = Actor(n_in, n_act, hidden, layers)
        if "action_limit" in net:
            actor.set_limit(float(net["action_limit"]))
        return actor
    bc = Actor(n_in, n_act, hidden, layers)
    if kind == "residual":
        return ResidualPolicy(bc, n_in, n_act, hidden, layers, float(net["residual_bound"]))
    if kind == "ibrl":
        critic = CriticEnsemble(int(net["critics"]), n_in, n_act, hidden, layers,
                                bool(net["layer_norm"]))  # fmt: skip
        return IBRLPolicy(bc, Actor(n_in, n_act, hidden, layers), critic)
    raise ValueError(f"network.kind={kind!r}; valid: {', '.join(NETWORK_KINDS)}")


def policy_from_checkpoint(
    cfg: TrainConfig,
    sizes: tuple[int, int, int],
    agent_state: dict[str, Any],
    epoch: int,
) -> tuple[GoalPolicy, dict[str, Any]]:
    """The acting policy of a checkpoint's agent state and its ``network`` metadata.

    ``sizes``: (observation, goal, action); ``epoch``: the epochs the checkpoint has run (in
    clip mode the actor is bounded by the limit of its last one). Reads the learner's saved
    tensors (``actor``, ``bc_actor``, ``critic``, the normalizers) into the acting module
    alone: the critic targets and optimizers are never built."""
    obs_size, goal_size, action_size = sizes
    finetuning = bool(agent_state.get("finetuning", False))
    net = network_metadata(cfg, obs_size + goal_size, action_size, finetuning)
    if cfg.schedule.mode == "clip":  # (the config allows clip mode with the plain actor only)
        # the bound of the checkpoint's last epoch, in the metadata: an exported or reloaded
        # policy acts as the trained one did
        net["action_limit"] = cfg.schedule.limit(max(epoch - 1, 0))
    module = build_policy_module(net)
    if net["kind"] == "ibrl":
        weights = {f"bc.{k}": v for k, v in agent_state["bc_actor"].items()}
        weights |= {f"rl.{k}": v for k, v in agent_state["actor"].items()}
        weights |= {f"critic.{k}": v for k, v in agent_state["critic"].items()}
    else:  # the actor: a plain MLP, or the residual policy (bc.*, residual.*) it became
        weights = agent_state["actor"]
    module.load_state_dict(weights)
    module.eval()
    norms = []
    for name, size in (("o_norm", obs_size), ("g_norm", goal_size)):
        norm = Normalizer(size, cfg.ddpg.clip_norm)
        norm.load_state_dict({k: v.numpy() for k, v in agent_state[name].items()})
        norms.append(norm)
    return GoalPolicy(module, norms[0], norms[1], cfg.ddpg.clip_obs), net
