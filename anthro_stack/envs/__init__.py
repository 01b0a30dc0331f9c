"""Gymnasium ids, generated from data: importing this module registers them.

``AnthroPush-v0`` and ``AnthroPickAndPlace-v0``: one env class (:class:`core.AnthroEnv`) and a
task per id; :data:`~anthro_stack.config.MAX_EPISODE_STEPS` steps per episode (truncation).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from anthro_stack.config import MAX_EPISODE_STEPS

#: id suffix -> task name
TASK_IDS = {"Push": "push", "PickAndPlace": "pick_and_place"}

ENV_IDS: dict[str, str] = {}
for _suffix, _task in TASK_IDS.items():
    _id = f"Anthro{_suffix}-v0"
    ENV_IDS[_task] = _id
    if _id not in gym.registry:
        gym.register(
            id=_id,
            entry_point="anthro_stack.envs.core:AnthroEnv",
            kwargs={"task": _task},
            max_episode_steps=MAX_EPISODE_STEPS,
        )


def make(env_id: str, **kwargs: Any) -> gym.Env:
    """``gym.make`` by a module-level name: ``functools.partial(make, id)`` pickles, so a
    spawned worker process can build the same env (importing this module registers the ids)."""
    return gym.make(env_id, **kwargs)
