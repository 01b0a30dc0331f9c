"""Expert datasets in Minari format (the Farama offline-RL standard).

:func:`collect_expert` runs the scripted expert and keeps only successful episodes (paper: 1000
per task); :func:`load_expert_episodes` reads them back as arrays for the replay buffer and
refuses a dataset of another task or observation layout. Datasets live under a project folder
(default ``datasets/``, git-ignored): Minari's location variable is set for the duration of each
call only, so nothing is written to the user's home directory.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
from collections.abc import Generator, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm import tqdm

from anthro_stack.envs import ENV_IDS
from anthro_stack.envs.expert import ScriptedExpert
from anthro_stack.envs.layout import LAYOUT_VERSION, observation_size
from anthro_stack.robot import DEFAULT_ROBOT

DEFAULT_ROOT = Path("datasets")


class DatasetError(ValueError):
    """A dataset that is missing, corrupt, or of another task/layout."""


@dataclass(frozen=True)
class DatasetKey:
    """Which expert dataset: its task, whether observations carry the command layer's state,
    the perturbation profile its episodes were recorded under (a name in
    ``controllers/randomization``) and the robot (a name in ``controllers/robots``)."""

    task: str
    command_state: bool = False
    profile: str = "nominal"
    robot: str = DEFAULT_ROBOT

    @property
    def id(self) -> str:
        """The Minari id: each key its own dataset."""
        name = f"{self.task}-command-state" if self.command_state else self.task
        if self.profile != "nominal":
            name = f"{name}-{self.profile}"
        if self.robot != DEFAULT_ROBOT:
            name = f"{self.robot}-{name}"
        return f"anthro/{name}/expert-v{LAYOUT_VERSION}"

    def env(self) -> gym.Env:
        """The env its episodes run in."""
        kwargs: dict[str, Any] = {
            "command_state": self.command_state,
            "randomization": self.profile,
        }
        if self.robot != DEFAULT_ROBOT:
            kwargs["robot"] = self.robot
        return gym.make(ENV_IDS[self.task], **kwargs)


@contextlib.contextmanager
def _minari_root(root: Path) -> Iterator[None]:
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(Path(root).resolve())
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


@dataclass(frozen=True)
class ExpertEpisodes:
    """Successful expert episodes as arrays (E episodes of T steps).

    Attributes:
        observation: (E, T+1, n). achieved_goal: (E, T+1, 3). desired_goal: (E, T, 3).
        action: (E, T, 4) in [-1, 1]. seeds: (E,) episode ids.
    """

    observation: np.ndarray
    achieved_goal: np.ndarray
    desired_goal: np.ndarray
    action: np.ndarray
    seeds: np.ndarray


def run_expert_episode(
    env: gym.Env, expert: ScriptedExpert, seed: int
) -> tuple[dict[str, list[np.ndarray]], list[np.ndarray], list[float], bool]:
    """One expert episode; returns (observations dict of lists, actions, rewards, success)."""
    obs, _ = env.reset(seed=seed)
    expert.reset()
    keys = ("observation", "achieved_goal", "desired_goal")
    observations = {k: [obs[k]] for k in keys}
    actions: list[np.ndarray] = []
    rewards: list[float] = []
    success = False
    done = False
    while not done:
        a = expert.act(obs).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        for k in keys:
            observations[k].append(obs[k])
        actions.append(a)
        rewards.append(float(r))
        success = bool(info["is_success"])
        done = term or trunc
    return observations, actions, rewards, success


#: the env and expert of one collection worker process (built once per process by
#: :func:`_init_worker`; the parent process never sets it)
_WORKER: tuple[gym.Env, ScriptedExpert] | None = None


def _make_expert(key: DatasetKey) -> tuple[gym.Env, ScriptedExpert]:
    env = key.env()
    core = env.unwrapped
    expert = ScriptedExpert(key.task, core.clip_limit, core.config.robot)  # type: ignore[attr-defined]
    return env, expert


def _init_worker(key: DatasetKey) -> None:
    global _WORKER
    _WORKER = _make_expert(key)


def _run_seed(ep_seed: int) -> tuple[int, tuple[Any, ...]]:
    assert _WORKER is not None
    return ep_seed, run_expert_episode(*_WORKER, ep_seed)


def _episodes_in_seed_order(
    key: DatasetKey, seeds: range, workers: int
) -> Generator[tuple[int, tuple[Any, ...]], None, None]:
    """(seed, episode) for ``seeds`` in order; ``workers`` > 1 runs them in that many
    processes (each episode is a function of its seed: every reset rebuilds the world and
    draws the episode's perturbation from its seed)."""
    if workers <= 1:
        env, expert = _make_expert(key)
        try:
            for s in seeds:
                yield s, run_expert_episode(env, expert, s)
        finally:
            env.close()
        return
    ctx = mp.get_context("spawn")
    with ctx.Pool(workers, _init_worker, (key,)) as pool:
        yield from pool.imap(_run_seed, seeds, chunksize=2)


def collect_expert(
    key: DatasetKey,
    episodes: int,
    root: Path = DEFAULT_ROOT,
    seed: int = 0,
    max_attempts_factor: float = 2.0,
    workers: int = 1,
) -> tuple[int, int]:
    """Record ``episodes`` successful expert episodes of the dataset ``key``; returns (kept,
    attempted).

    The kept episodes are the first successful ones in seed order from ``seed`` on, whatever
    ``workers`` (processes running episodes side by side): the same dataset as a serial run
    (an episode is a function of its seed whatever its worker's env ran before,
    ``tests/sim/test_scene.py``).
    Under a perturbation profile (``key.profile``) each episode draws its perturbation from
    its seed, and the expert acts on what the robot perceives (a dataset of its own)."""
    from minari import create_dataset_from_buffers
    from minari.data_collector import EpisodeBuffer

    from anthro_stack.randomization import load_profile

    task, profile = key.task, key.profile
    if Path(profile).suffix or load_profile(profile).name != profile:
        raise ValueError(
            f"profile {profile!r}: a dataset's profile is a name in controllers/randomization"
        )

    buffers: list[EpisodeBuffer] = []
    attempted = 0
    limit = int(episodes * max_attempts_factor) + 10
    run = _episodes_in_seed_order(key, range(seed, seed + limit), workers)
    with tqdm(total=episodes, desc=f"expert {task}", unit="ep") as bar:
        for ep_seed, (obs, actions, rewards, success) in run:
            attempted += 1
            bar.set_postfix(success_rate=f"{(len(buffers) + success) / attempted:.3f}")
            if not success:
                continue
            T = len(actions)
            buffers.append(
                EpisodeBuffer(
                    id=len(buffers),
                    seed=ep_seed,
                    observations={k: np.asarray(v) for k, v in obs.items()},
                    actions=np.asarray(actions),
                    rewards=list(rewards),
                    terminations=[False] * T,
                    truncations=[False] * (T - 1) + [True],
                    infos={},
                )
            )
            bar.update(1)
            if len(buffers) >= episodes:
                break
    run.close()  # stops the workers
    if len(buffers) < episodes:
        raise RuntimeError(
            f"only {len(buffers)} of {episodes} expert episodes succeeded in {attempted} attempts"
        )
    with _minari_root(root):
        from minari import delete_dataset, list_local_datasets

        ds_id = key.id
        if ds_id in list_local_datasets():
            delete_dataset(ds_id)
        create_dataset_from_buffers(
            dataset_id=ds_id,
            buffer=buffers,
            env=ENV_IDS[task],
            eval_env=ENV_IDS[task],
            algorithm_name="anthro_stack.envs.expert.ScriptedExpert",
            description=f"Successful scripted-expert episodes of {ENV_IDS[task]} "
            f"(observation layout v{LAYOUT_VERSION}), robot {key.robot}, first seed {seed}, "
            f"perturbation profile {profile}.",
            code_permalink="anthro_stack/envs/expert.py",
        )
    return len(buffers), attempted


def load_expert_episodes(key: DatasetKey, root: Path = DEFAULT_ROOT) -> ExpertEpisodes:
    """Read the expert dataset ``key``; refuse a missing, corrupt or mismatched one."""
    import minari

    task, profile, command_state = key.task, key.profile, key.command_state
    ds_id = key.id
    with _minari_root(root):
        try:
            ds = minari.load_dataset(ds_id)
        except Exception as exc:  # minari raises several types for missing/corrupt files
            raise DatasetError(
                f"cannot load expert dataset {ds_id!r} from "
                f"{Path(root).resolve()}: {exc}. Create it with "
                f"`anthro-stack collect-expert --task {task}"
                + ("" if profile == "nominal" else f" --randomize {profile}")
                + ("" if key.robot == DEFAULT_ROBOT else f" --robot {key.robot}")
                + "`"
            ) from exc
        env_id = ds.spec.env_spec.id if ds.spec.env_spec is not None else None
        if env_id != ENV_IDS[task]:
            raise DatasetError(f"dataset {ds_id!r} is for {env_id!r}, not {ENV_IDS[task]!r}")
        n = observation_size(task, command_state)
        obs, ag, dg, act, seeds = [], [], [], [], []
        try:
            episodes = list(ds.iterate_episodes())
        except Exception as exc:  # h5py raises OSError and others on damaged files
            raise DatasetError(f"dataset {ds_id!r} is corrupt: {exc}") from exc
        for ep in episodes:
            o = ep.observations
            if not isinstance(o, dict) or o["observation"].shape[-1] != n:
                raise DatasetError(
                    f"dataset {ds_id!r}: observation layout does not "
                    f"match {task} (expected {n} values per observation)"
                )
            obs.append(o["observation"])
            ag.append(o["achieved_goal"])
            dg.append(o["desired_goal"][:-1])
            act.append(ep.actions)
            seeds.append(ep.id)
    lengths = {a.shape[0] for a in act}
    if len(lengths) != 1:
        raise DatasetError(f"dataset {ds_id!r}: episodes of unequal length {lengths}")
    return ExpertEpisodes(np.array(obs), np.array(ag), np.array(dg), np.array(act), np.array(seeds))
