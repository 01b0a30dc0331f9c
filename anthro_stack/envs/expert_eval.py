"""Measure the scripted expert's success rate: ``python -m anthro_stack.envs.expert_eval``."""

from __future__ import annotations

import argparse

import gymnasium as gym
from tqdm import tqdm

from anthro_stack.config import MAX_EPISODE_STEPS
from anthro_stack.envs import ENV_IDS
from anthro_stack.envs.expert import ScriptedExpert


def expert_success(task: str, seeds: range, progress: bool = True) -> list[bool]:
    env = gym.make(ENV_IDS[task])
    core = env.unwrapped
    expert = ScriptedExpert(task, core.clip_limit, core.config.robot)  # type: ignore[attr-defined]
    out = []
    for seed in tqdm(seeds, desc=f"expert {task}", disable=not progress):
        obs, _ = env.reset(seed=seed)
        expert.reset()
        info: dict[str, object] = {}
        for _ in range(MAX_EPISODE_STEPS):
            obs, _, _, _, info = env.step(expert.act(obs))
        out.append(bool(info["is_success"]))
    env.close()
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--task", choices=list(ENV_IDS), default="push")
    p.add_argument("--episodes", type=int, default=500)
    p.add_argument("--seed", type=int, default=5000)
    a = p.parse_args(argv)
    res = expert_success(a.task, range(a.seed, a.seed + a.episodes))
    print(
        f"expert {a.task}: {sum(res)}/{len(res)} = {100 * sum(res) / len(res):.1f} % "
        f"(seeds {a.seed}..{a.seed + a.episodes - 1})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
