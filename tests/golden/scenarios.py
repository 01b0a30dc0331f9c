"""Golden-trace scenarios: recorded episodes of the one action path, replayed by
``tests/test_golden.py``.

Each scenario returns named arrays: what an observer of the robot sees (observations, rewards,
the guard's status per tick) and what the motors get (every command the guard writes, read
from the target's command log). ``write`` records them into ``tests/golden/*.npz``; a change of
behaviour shows as a trace that no longer matches, and is accepted by recording anew:

    python -m tests.golden.scenarios            # writes every trace
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

import anthro_stack.envs  # noqa: F401  (registers the ids)
from anthro_stack.command import CommandLayer, start_pose
from anthro_stack.config import MAX_EPISODE_STEPS, ControllerConfig, load_controller_config
from anthro_stack.control.ik import ArmKinematics
from anthro_stack.envs import ENV_IDS
from anthro_stack.envs.expert import ScriptedExpert
from anthro_stack.sim import Scene
from anthro_stack.targets.kinematic import KinematicTarget
from anthro_stack.targets.pybullet import PyBulletTarget
from anthro_stack.types import JointCommand

HERE = Path(__file__).parent
Trace = dict[str, np.ndarray]


def _commands(log: list[JointCommand]) -> np.ndarray:
    return np.array([c.position for c in log])


def episode(task: str, profile: str, steps: int = MAX_EPISODE_STEPS) -> Trace:
    """One episode of the scripted expert in the env (seed 11), its actions salted with a
    non-finite one every 25 steps: observations, rewards, success, and every command the
    motors got."""
    env = gym.make(ENV_IDS[task], randomization=None if profile == "nominal" else profile)
    core = env.unwrapped
    expert = ScriptedExpert(task)
    obs, _ = env.reset(seed=11)
    expert.reset()
    log: list[JointCommand] = []
    core.target.log = log  # type: ignore[attr-defined]
    rows, rewards, success = [obs["observation"]], [], []
    for k in range(steps):
        action = expert.act_obs(obs)
        if k % 25 == 24:
            action = np.array([np.nan, 0.0, np.inf, 0.0])
        obs, reward, _, _, info = env.step(action.astype(np.float32))
        rows.append(obs["observation"])
        rewards.append(reward)
        success.append(info["is_success"])
    env.close()
    return {
        "observation": np.array(rows),
        "reward": np.array(rewards, dtype=np.float64),
        "success": np.array(success, dtype=bool),
        "commands": _commands(log),
    }


def handovers() -> Trace:
    """The command layer on the PyBullet arm through every hand-over to the guard's own
    command: actions, a NaN and an infinite action, a watchdog stall (ticks with no action),
    an e-stop and its reset, then ticks whose wishes jump, break a position bound or are not
    finite; one status per tick, every command written."""
    cfg = load_controller_config()
    with Scene(with_cube=True) as scene:
        scene.reset_joints(start_pose(cfg, hand_closed=True))
        target = PyBulletTarget(scene)
        log: list[JointCommand] = []
        target.log = log
        layer = CommandLayer(target, cfg, action_mode="scale", gripper_blocked=True)
        layer.start()
        statuses: list[int] = []

        def step(action: list[float]) -> None:
            report = layer.act(np.array(action))
            statuses.append(int(report.status))
            statuses.extend(int(layer.tick()) for _ in range(cfg.rates.ticks_per_action))

        for action in ([0.3, 0.2, -0.4, 0.0], [-0.5, 0.1, 0.2, 0.0], [np.nan, 0, 0, 0]):
            step(action)
        step([np.inf, 0.0, 0.0, 0.0])
        step([0.2, -0.6, 0.0, 0.0])
        stall = int(cfg.guard.command_timeout / target.dt) + 5
        statuses.extend(int(layer.tick()) for _ in range(stall))  # the watchdog runs out
        step([0.1, 0.1, 0.1, 0.0])
        layer.estop()
        step([0.4, 0.0, 0.0, 0.0])
        if not layer.reset_estop():
            raise RuntimeError("the e-stop's reset was refused")
        step([0.0, 0.4, 0.0, 0.0])
        guard = layer.guard
        guard.feed()
        wish = guard.q.copy()
        for change in (0.3, np.nan, 10.0):  # a jump, a non-finite wish, past the bound
            bad = wish.copy()
            bad[1] += change
            statuses.extend(int(guard.tick(w).status) for w in (bad, bad, wish))
        return {"status": np.array(statuses), "commands": _commands(log)}


def in_planner_failure(
    failure: tuple[list[float], ...], cfg: ControllerConfig, kin: ArmKinematics | None = None
) -> tuple[KinematicTarget, CommandLayer]:
    """A started layer on a kinematic arm put in one recorded state Ruckig refuses
    (``failure``: position, velocity, acceleration, goal): the guard's stream and the planner
    at that state, the goal set, the watchdog fed."""
    q, v, a, goal = (np.array(x, dtype=float) for x in failure)
    target = KinematicTarget(q, 1.0 / cfg.rates.control)
    layer = CommandLayer(target, cfg, kin=kin, action_mode="clip")
    layer.start()
    layer.guard.q, layer.guard.v, layer.guard.a = q.copy(), v.copy(), a.copy()
    target.v = v.copy()
    layer.trajectory.reset(q, v, a)
    layer.trajectory.set_target(goal)
    layer.guard.feed()
    return target, layer


def planner_failures() -> Trace:
    """The two recorded states Ruckig refuses: the guard's stop takes over (statuses per
    tick), then actions plan again from what it wrote."""
    from tests.test_command import RUCKIG_FAILURES

    cfg = load_controller_config()
    statuses: list[int] = []
    commands = []
    for failure in RUCKIG_FAILURES:
        target, layer = in_planner_failure(failure, cfg)
        statuses.extend(int(layer.tick()) for _ in range(20))
        for _ in range(5):
            statuses.append(int(layer.step(np.array([0.0, 0.0, 0.01, 0.0])).status))
        commands.append(np.array([c.position for c in target.commands]))
    return {"status": np.array(statuses), "commands": np.concatenate(commands)}


#: every trace by name: its scenario (the name is its file, ``tests/golden/<name>.npz``)
SCENARIOS: dict[str, Callable[[], Trace]] = {
    "push_nominal": lambda: episode("push", "nominal"),
    "push_realistic": lambda: episode("push", "realistic"),
    "pick_and_place_nominal": lambda: episode("pick_and_place", "nominal"),
    "pick_and_place_realistic": lambda: episode("pick_and_place", "realistic"),
    "handovers": handovers,
    "planner_failures": planner_failures,
}


def load(name: str) -> Trace:
    with np.load(HERE / f"{name}.npz") as data:
        return {k: data[k] for k in data.files}


def write(names: list[str]) -> None:
    for name in names:
        np.savez_compressed(HERE / f"{name}.npz", **SCENARIOS[name]())
        print(f"wrote {HERE / name}.npz")


if __name__ == "__main__":
    write(sys.argv[1:] or list(SCENARIOS))
