"""Turn a training run's checkpoint into a policy folder (weights + metadata)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from anthro_stack.config import load_controller_config
from anthro_stack.envs.layout import LAYOUT_VERSION, layout_dict
from anthro_stack.export.policy import save_policy
from anthro_stack.rl.config import TrainConfig, migrate_config
from anthro_stack.rl.policy import policy_from_checkpoint
from anthro_stack.rl.train import load_checkpoint
from anthro_stack.robot import robot_identity


def package_run(
    run: Path, out: Path, training_extra: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Write ``out/policy.safetensors`` and ``out/policy.json`` from ``run/checkpoint.pt``.

    The metadata names the run by its folder's name (``training.run``), not its path."""
    from anthro_stack.config import from_dict

    state = load_checkpoint(Path(run) / "checkpoint.pt")
    cfg = from_dict(TrainConfig, migrate_config(json.loads(state["config"])))
    if cfg.action_path != "command_layer":
        raise ValueError(
            f"{run}: trained with action_path={cfg.action_path!r}; only runs trained through the "
            "command layer are packaged (deployment runs every action through it)"
        )
    layout = layout_dict(cfg.task, cfg.command_state)
    n_obs = int(layout["policy_input_size"]) - 3  # type: ignore[call-overload]
    # the acting half only: no learner, no discount
    epoch = int(state["epoch"])
    policy, network = policy_from_checkpoint(cfg, (n_obs, 3, 4), state["agent"], epoch)
    ctrl = load_controller_config(robot=cfg.robot)
    meta: dict[str, Any] = {
        "task": cfg.task,
        "layout_version": LAYOUT_VERSION,
        "layout": layout,
        "network": {
            **network,  # kind (and its settings), input and action sizes, hidden, layers
            "clip_obs": cfg.ddpg.clip_obs,
            "clip_norm": cfg.ddpg.clip_norm,
            "normalizer": "folded into the exported graph",
        },
        "action": {
            "names": ["dx", "dy", "dz", "dgrip"],
            # the policy's output: [-1, 1] in scale mode, metres within the limit in clip mode
            "range": [-network["action_limit"], network["action_limit"]]
            if "action_limit" in network
            else [-1.0, 1.0],
            "clip_limit": cfg.schedule.limit(max(epoch - 1, 0)),
            "clip_schedule": {
                "limits": list(cfg.schedule.limits),
                "starts": list(cfg.schedule.starts),
            },
            "mode": cfg.schedule.mode,
            "scale": (
                "metres per policy step = action x clip_limit"
                if cfg.schedule.mode == "scale"
                else "metres per policy step = clip(action, -clip_limit, clip_limit)"
            ),
        },
        "robot": robot_identity(ctrl.robot),  # the robot the run trained
        "rates": {
            "policy_hz": ctrl.rates.policy,
            "control_hz": ctrl.rates.control,
            "physics_hz": ctrl.rates.physics,
        },
        "training": {
            "run": Path(run).name,  # the run folder's name: no machine path
            "seed": int(state["seed"]),
            "epochs": epoch,
            "env_steps": int(state["env_steps"]),
            "config": cfg.to_dict(),
            "config_sha256": cfg.digest(),
            **(training_extra or {}),
        },
    }
    save_policy(
        Path(out),
        policy.module,
        policy.o_norm.mean,
        policy.o_norm.std,
        policy.g_norm.mean,
        policy.g_norm.std,
        meta,
    )
    return meta
