"""Sim deployment: run an exported policy (or the scripted expert) through the command layer.

Used by ``anthro-stack deploy`` and ``anthro-stack eval``. The policy runs in onnxruntime
(:class:`anthro_stack.runtime.OnnxPolicy`); its actions go through the same command layer as in
training, on the PyBullet target.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from tqdm import tqdm

from anthro_stack.config import MAX_EPISODE_STEPS, RatesConfig, load_controller_config
from anthro_stack.envs import ENV_IDS
from anthro_stack.envs.expert import ScriptedExpert
from anthro_stack.fileio import atomic_path
from anthro_stack.randomization import Profile
from anthro_stack.robot import DEFAULT_ROBOT, load_robot
from anthro_stack.runtime import OnnxPolicy, Policy, RealTimeLoop, realtime
from anthro_stack.safety.limits import StreamLimits
from anthro_stack.types import JointCommand, Status
from anthro_stack.view.capture import StepSink, Where, World, publish, tick_rows, view_step


@dataclass(frozen=True)
class EpisodeMetrics:
    """What one episode measured, beyond success.

    Attributes:
        episode_return: sum of the sparse rewards (-1 per step the cube is off the goal).
        steps_to_success: first policy step (1-based) at which the task was solved, or None.
        rms_acceleration, rms_jerk: RMS over ticks and arm joints of the commanded joint
            acceleration [rad/s^2] and jerk [rad/s^3] (finite differences of the stream the
            guard wrote, as in the ``deploy --plot`` figure).
        at_limit_fraction: fraction of ticks on which some arm joint's commanded velocity,
            acceleration or jerk was within 1 % of its configured limit.
    """

    episode_return: float
    steps_to_success: int | None
    rms_acceleration: float
    rms_jerk: float
    at_limit_fraction: float


@dataclass(frozen=True)
class Capture:
    """What a run shows and keeps: :func:`run` and :func:`run_can`.

    Attributes:
        progress: a progress bar (and, in :func:`run`, a line per episode; :func:`run_can`
            prints its episode lines always: they come from a real-time run).
        frames: the first episode's rendered frames, every second policy step
            (``DeployResult.frames``; :func:`run` only).
        commands: the commands the safety guard wrote in the first episode
            (``DeployResult.commands``; :func:`run` only).
        sinks: where every policy step goes as a :class:`~anthro_stack.view.recording.
            ViewStep` (a live 3D view, a recording); nothing is built for the view without one.
    """

    progress: bool = True
    frames: bool = False
    commands: bool = False
    sinks: tuple[StepSink, ...] = ()


@dataclass
class DeployResult:
    seeds: list[int]
    successes: list[bool]
    frames: list[np.ndarray] = field(default_factory=list)
    commands: list[JointCommand] = field(default_factory=list)
    statuses: dict[str, int] = field(default_factory=dict)  # ticks per status (CAN runs)
    faults: list[tuple[int, str]] = field(default_factory=list)  # (seed, fault) (CAN runs)
    #: (seed, ticks more than a period late, the worst lateness [s]) of each CAN episode whose
    #: host loop overran (:class:`~anthro_stack.runtime.TickClock`)
    overruns: list[tuple[int, int, float]] = field(default_factory=list)
    metrics: list[EpisodeMetrics] = field(default_factory=list)

    @property
    def success_rate(self) -> float:
        return float(np.mean(self.successes)) if self.successes else float("nan")

    def summary(self) -> dict[str, float]:
        """Means over the episodes (steps to success over the successful ones)."""
        m = self.metrics
        steps = [x.steps_to_success for x in m if x.steps_to_success is not None]
        mean = lambda xs: float(np.mean(xs)) if len(xs) else float("nan")  # noqa: E731
        return {
            "success_rate": self.success_rate,
            "mean_return": mean([x.episode_return for x in m]),
            "mean_steps_to_success": mean(steps),
            "rms_acceleration": mean([x.rms_acceleration for x in m]),
            "rms_jerk": mean([x.rms_jerk for x in m]),
            "at_limit_fraction": mean([x.at_limit_fraction for x in m]),
        }


def stream_smoothness(
    commands: list[JointCommand], v_max: np.ndarray, a_max: np.ndarray, j_max: np.ndarray,
    dt: float,
) -> tuple[float, float, float]:  # fmt: skip
    """(RMS acceleration, RMS jerk, fraction of ticks at a limit) of the arm joints of a
    written stream (see :class:`EpisodeMetrics`)."""
    Q = np.array([c.position[:-1] for c in commands])
    if len(Q) < 4:
        return float("nan"), float("nan"), float("nan")
    V = np.diff(Q, axis=0) / dt
    A = np.diff(V, axis=0) / dt
    Jk = np.diff(A, axis=0) / dt
    near = 0.99
    at = (
        (np.abs(V[2:]) >= near * v_max[:-1]).any(1)
        | (np.abs(A[1:]) >= near * a_max[:-1]).any(1)
        | (np.abs(Jk) >= near * j_max[:-1]).any(1)
    )
    return float(np.sqrt(np.mean(A**2))), float(np.sqrt(np.mean(Jk**2))), float(at.mean())


def make_policy(task: str, policy: str | Path | Policy, robot: str | None = None) -> Policy:
    """``"expert"`` (the scripted expert, for ``robot``, default ``anthro_arm``) or a policy
    folder (its ONNX export, for the robot it was trained for: another ``robot`` is refused);
    a :class:`Policy` passes as it is."""
    if not isinstance(policy, str | Path):
        return policy
    if str(policy) == "expert":
        return ScriptedExpert(task, robot=load_robot(robot or DEFAULT_ROBOT))  # scaled
    onnx_policy = OnnxPolicy(Path(policy), None if robot is None else load_robot(robot))
    if onnx_policy.task != task:
        raise ValueError(f"policy {policy} was trained for {onnx_policy.task!r}, not {task!r}")
    return onnx_policy


def check_rates(agent: Policy, rates: RatesConfig, bus_rate: float | None = None) -> None:
    """Refuse, in one line, a policy trained at other policy or control rates than the
    controller's (``rates``), and a bus whose
    control rate is not the controller's: a policy's actions mean motions per policy period
    of ``ticks_per_action`` control ticks."""
    meta = getattr(agent, "meta", None)
    if meta is not None:
        trained = meta["rates"]
        for key, have in (("policy_hz", rates.policy), ("control_hz", rates.control)):
            if abs(float(trained[key]) - have) > 1e-9:
                raise ValueError(
                    f"policy trained at rates.{key.removesuffix('_hz')} = {trained[key]} Hz, "
                    f"the controller runs {have} Hz (controllers/controller.toml [rates])"
                )
    if bus_rate is not None and abs(bus_rate - rates.control) > 1e-9:
        raise ValueError(
            f"can bus.control_rate = {bus_rate} Hz, the controller's rates.control = "
            f"{rates.control} Hz: they must be equal (controllers/can.toml [bus])"
        )


def run(
    task: str,
    policy: str | Path | Policy,
    episodes: int,
    seed: int,
    capture: Capture = Capture(),
    randomization: str | Path | Profile | None = None,
) -> DeployResult:
    """``episodes`` episodes from reset seed ``seed`` on, under a perturbation profile if
    given (:mod:`anthro_stack.randomization`), keeping what ``capture`` asks of the first;
    ``policy``: as :func:`make_policy` takes it (a made one is reused). The robot is the
    policy's."""
    agent_ = make_policy(task, policy)
    ctrl = load_controller_config(robot=agent_.robot.name)
    check_rates(agent_, ctrl.rates)
    env = gym.make(
        ENV_IDS[task],
        render_mode="rgb_array" if capture.frames else None,
        command_state=agent_.command_state,
        randomization=randomization,
        robot=agent_.robot.name,
    )
    options = {"clip_limit": agent_.clip_limit, "action_mode": agent_.action_mode}
    v_max, a_max, j_max = (
        np.array(x) for x in (ctrl.max_velocity, ctrl.max_acceleration, ctrl.max_jerk)
    )
    result = DeployResult([], [])
    progress = capture.progress
    bar = tqdm(range(episodes), desc=f"deploy {task}", unit="ep", disable=not progress)
    for i in bar:
        s = seed + i
        obs, _ = env.reset(seed=s, options=options)
        agent_.reset()
        target = env.unwrapped.target  # type: ignore[attr-defined]
        episode_log: list[JointCommand] = []
        target.log = episode_log
        info: dict[str, object] = {"is_success": False}
        steps = (
            env.spec.max_episode_steps
            if env.spec and env.spec.max_episode_steps
            else MAX_EPISODE_STEPS
        )
        episode_return, first_success = 0.0, None
        for t in range(steps):
            a = agent_.act_obs(obs)
            logged = len(episode_log)
            obs, reward, term, trunc, info = env.step(a.astype(np.float32))
            if capture.sinks:
                ticks = tick_rows(episode_log[logged:])
                _publish_sim(env, info, float(reward), Where(i, s, t), ticks, capture)
            episode_return += float(reward)
            if first_success is None and info["is_success"]:
                first_success = t + 1
            if capture.frames and i == 0 and t % 2 == 0:
                result.frames.append(env.render())  # type: ignore[arg-type]
            if term or trunc:
                break
        target.log = None
        if capture.commands and i == 0:
            result.commands.extend(episode_log)
        rms_a, rms_j, at_limit = stream_smoothness(episode_log, v_max, a_max, j_max, target.dt)
        result.metrics.append(EpisodeMetrics(episode_return, first_success, rms_a, rms_j, at_limit))
        result.seeds.append(s)
        result.successes.append(bool(info["is_success"]))
        if progress:
            bar.write(f"episode {i} seed {s}: {'success' if info['is_success'] else 'failure'}")
        bar.set_postfix(success_rate=f"{np.mean(result.successes):.2f}")
    env.close()
    return result


def _publish_sim(
    env: gym.Env, info: dict[str, Any], reward: float, where: Where, ticks: np.ndarray,
    capture: Capture,
) -> None:  # fmt: skip
    """The step's view (:mod:`anthro_stack.view.capture`) to ``capture.sinks``; the arm's
    state is PyBullet's (reading the target would draw its encoder noise), read without side
    effects; a refused action has no hand target (NaN)."""
    u: Any = env.unwrapped
    pos, quat, _, _ = u.scene.cube_state()
    target = np.full(3, np.nan) if info["action_refused"] else info["hand_target"]
    world = World(np.concatenate([pos, quat]), u.task.goal, info["is_success"], target, reward)
    step = view_step(u.layer, u.scene.positions(), where, world, Status[info["status"]], ticks)
    publish(capture.sinks, step)


def write_gif(frames: list[np.ndarray], path: Path, fps: int = 6) -> None:
    import imageio.v2 as imageio

    if not frames:
        raise ValueError("no frames to write")
    with atomic_path(path) as tmp:
        imageio.mimsave(tmp, list(frames), duration=1.0 / fps, loop=0)


def plot_commands(
    commands: list[JointCommand],
    limits: StreamLimits,
    names: tuple[str, ...],
    dt: float,
    path: Path,
) -> None:
    """Joint position, velocity, acceleration and jerk of the written stream's arm joints
    (``names``: the robot's arm joints), the guard's ``limits`` drawn."""
    from anthro_stack.plots import pyplot, save_figure

    plt = pyplot()

    limits_v, limits_a, limits_j = limits.max_velocity, limits.max_acceleration, limits.max_jerk
    lower, upper, n = limits.lower, limits.upper, len(names)

    Q = np.array([c.position[:-1] for c in commands])
    t = np.arange(len(Q)) * dt
    V = np.diff(Q, axis=0) / dt
    A = np.diff(V, axis=0) / dt
    Jk = np.diff(A, axis=0) / dt
    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    series = (
        (Q, t, "position [rad]", None),
        (V, t[1:], "velocity [rad/s]", limits_v),
        (A, t[2:], "acceleration [rad/s²]", limits_a),
        (Jk, t[3:], "jerk [rad/s³]", limits_j),
    )
    for ax, (data, tt, label, lim) in zip(axes, series, strict=True):
        for j in range(n):
            ax.plot(tt, data[:, j], color=f"C{j}", lw=1, label=names[j] if lim is None else None)
            if lim is not None:
                ax.axhline(lim[j], color=f"C{j}", ls=":", lw=0.8)
                ax.axhline(-lim[j], color=f"C{j}", ls=":", lw=0.8)
        if lim is None:
            for j in range(n):
                ax.axhline(lower[j], color=f"C{j}", ls=":", lw=0.6)
                ax.axhline(upper[j], color=f"C{j}", ls=":", lw=0.6)
            ax.legend(fontsize=7, ncol=4)
        ax.set_ylabel(label)
    axes[0].set_title("commands written by the safety guard (dotted: configured limits)")
    axes[-1].set_xlabel("time [s]")
    save_figure(fig, path, dpi=100)


class _Sensing(NamedTuple):
    """Where a CAN episode's observation comes from: the CAN ``target``'s joint states, the
    cube ``camera`` (:class:`~anthro_stack.envs.object_sensor.ObjectSensor`) and the
    ``builder`` (:class:`~anthro_stack.envs.observation.ObservationBuilder`) that makes them
    one observation."""

    target: Any
    camera: Any
    builder: Any


class _CanTask(NamedTuple):
    """A CAN episode's task: its goal, the cube's half-extents the robot believes, the
    plant's true cube (position, quaternion xyzw) and the task that judges it (for the view)."""

    goal: np.ndarray
    cube_half: tuple[float, float, float]
    plant_cube: Any
    task: Any


class _CanEpisode:
    """One CAN episode's policy step and tick bookkeeping (the hooks of
    :class:`~anthro_stack.runtime.RealTimeLoop`): the observation from ``sensing`` (the CAN
    joint states and the cube camera), the policy, the command layer; per tick the status count
    and the camera's clock; the host loop's tick jitter (``jitter_std`` [s], drawn from
    ``rng``); with view sinks (``where``: the episode and seed), each policy step's view."""

    def __init__(
        self,
        layer: Any,
        sensing: _Sensing,
        agent: Policy,
        task: _CanTask,
        jitter: tuple[float, np.random.Generator],
        sinks: tuple[StepSink, ...] = (),
        where: Where = Where(0, 0, 0),
    ) -> None:
        self.layer = layer
        self.target, self.camera, self.builder = sensing
        self.agent, self.task, self.goal, self.cube_half = agent, task, task.goal, task.cube_half
        self.jitter_std, self.rng = jitter
        self.sinks, self.where = sinks, where
        self.t = 0.0  # [s] since the episode's start, the sum of the tick periods
        self.period = layer.dt  # this tick's period [s]
        self.statuses: dict[str, int] = {}
        self.steps = 0
        self.worst = Status.OK  # the worst status since the last action (the view's)
        self.written: list[JointCommand] = []  # this step's commands (with view sinks)
        self.hand_target = np.full(3, np.nan)
        from anthro_stack.control.clearance import ObjectBox

        self._box = ObjectBox

    def next_period(self) -> float:
        """The time to the next tick [s]: a period with the host loop's jitter."""
        dt = self.layer.dt
        z = self.rng.normal(0.0, self.jitter_std / dt)
        self.period = dt * (1.0 + float(np.clip(z, -0.5, 0.5)))
        return self.period

    def act(self) -> None:
        st = self.target.read_state()
        if self.sinks and self.steps:
            self.publish(st.position)
        self.steps += 1
        cube_pos, rpy, lin, ang = self.camera.estimate(self.t)
        o = self.builder.build(
            st.position, st.velocity, cube_pos, rpy, lin, ang,
            command=self.layer.written,  # what the guard last wrote (command-state obs)
        )  # fmt: skip
        a = self.agent.act_obs(
            {"observation": o, "achieved_goal": cube_pos, "desired_goal": self.goal}
        )
        # the layer makes it metres (scale or clip), pads closed in Push, and keeps the hand
        # off the cube where the camera sees it
        report = self.layer.act(a, self._box(cube_pos, float(rpy[2]), self.cube_half))
        self.worst = report.status
        self.hand_target = np.full(3, np.nan) if report.refused else report.hand_target

    def publish(self, measured: np.ndarray) -> None:
        """The view of the step that just ended (its ticks, the plant's cube)."""
        pos, quat, _, _ = self.task.plant_cube()
        success = bool(self.task.task.is_success(pos, self.goal))
        reward = float(self.task.task.reward_of(success))
        world = World(np.concatenate([pos, quat]), self.goal, success, self.hand_target, reward)
        where = self.where._replace(step=self.steps - 1)
        step = view_step(self.layer, measured, where, world, self.worst, tick_rows(self.written))
        self.written = []
        publish(self.sinks, step)

    def after_tick(self, _t: float, status: Any) -> None:
        self.statuses[status.name] = self.statuses.get(status.name, 0) + 1
        if self.sinks:
            self.worst = max(self.worst, status)
            self.written.append(self.layer.written)
        self.t += self.period
        self.camera.record(self.t)


def run_can(
    task: str,
    policy: str | Path | Policy,
    episodes: int,
    seed: int,
    max_steps: int = MAX_EPISODE_STEPS,
    capture: Capture = Capture(),
    channel: str = "anthro_deploy",
    randomization: str | Path | Profile | None = None,
) -> DeployResult:
    """The same episodes over CAN: runtime -> command layer -> CanTarget -> virtual bus ->
    mock motors on a PyBullet plant of the same scene (arm + cube), in real time.

    The observation comes from the CAN joint states (kinematics) and the cube's pose from the
    plant (the "object estimate"); goals and success come from the same task code as the env.
    Under a perturbation profile each episode draws its perturbation from its seed as the env
    does and applies it through the same pieces: the scene's physics, the rig's motors and
    encoders (:class:`~anthro_stack.hil.rig.MockRig` ``actuation``), the cube camera
    (:class:`~anthro_stack.envs.object_sensor.ObjectSensor`) and the host loop's tick jitter.
    """
    import dataclasses

    from anthro_stack.command import CommandLayer, start_pose
    from anthro_stack.control.ik import ArmKinematics
    from anthro_stack.envs import perturb
    from anthro_stack.envs.core import TASKS
    from anthro_stack.envs.object_sensor import ObjectSensor
    from anthro_stack.hil.rig import MockRig
    from anthro_stack.randomization import Perturbation, episode_rng, resolve_profile
    from anthro_stack.runtime import ObservationBuilder
    from anthro_stack.sim import Scene
    from anthro_stack.targets.can.config import load_can_config
    from anthro_stack.targets.can.target import CanTarget

    agent = make_policy(task, policy)
    robot = agent.robot
    ctrl = load_controller_config(robot=robot.name)
    can_cfg = load_can_config(robot=robot.name)
    can_cfg = dataclasses.replace(can_cfg, bus=dataclasses.replace(can_cfg.bus, channel=channel))
    check_rates(agent, ctrl.rates, can_cfg.bus.control_rate)
    kin = ArmKinematics(robot=robot)
    builder = ObservationBuilder(task, kin, command_state=agent.command_state)
    task_obj = TASKS[task](ctrl.task_region)
    profile = resolve_profile(randomization)
    scene = Scene(with_cube=True, robot=robot)
    base = scene.config
    cube_half = (base.cube_size / 2,) * 3  # the size the robot believes (not a randomized one)
    result = DeployResult([], [])
    dt = 1.0 / ctrl.rates.control
    bar = tqdm(
        range(episodes), desc=f"deploy {task} over CAN", unit="ep", disable=not capture.progress
    )
    for i in bar:
        s = seed + i
        rng = np.random.default_rng(s)
        prng = episode_rng(s)
        p = Perturbation() if profile.is_nominal else profile.sample(prng)
        scene.rebuild(p.scene_config(base))
        obj, goal = task_obj.reset(rng)
        obj, goal = perturb.on_table(obj, goal, scene.config)
        task_obj.goal = goal
        q0 = start_pose(ctrl, hand_closed=task_obj.gripper_blocked)
        scene.reset_joints(q0)
        scene.reset_cube(obj)
        perturb.apply_physics(p, scene)
        actuation = perturb.actuation(p, dt, robot.name)

        def plant_cube() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
            """The plant's cube (position, quaternion, velocities), read between its steps."""
            with rig.lock:
                return scene.cube_state()

        def true_cube() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
            pos, quat, lin, ang = plant_cube()
            return pos, scene.euler(quat), lin, ang

        agent.reset()
        with (
            realtime(),  # from before the rig starts (RealTimeLoop.run nests in it)
            MockRig(can_cfg, q0, scene=scene, seed=s, actuation=actuation) as rig,
            CanTarget(can_cfg) as target,
        ):
            camera = ObjectSensor(perturb.camera(p), true_cube, prng)
            layer = CommandLayer(
                target,
                ctrl,
                kin=kin,
                clip_limit=agent.clip_limit,
                action_mode=agent.action_mode,
                gripper_blocked=task_obj.gripper_blocked,
            )

            episode = _CanEpisode(
                layer, _Sensing(target, camera, builder), agent,
                _CanTask(goal, cube_half, plant_cube, task_obj),
                (actuation.tick_jitter_std, prng), capture.sinks, Where(i, s, 0),
            )  # fmt: skip
            clock = RealTimeLoop(layer, dt, ctrl.rates.ticks_per_action).run(
                max_steps * ctrl.rates.ticks_per_action,
                episode.act,
                period=episode.next_period if actuation.tick_jitter_std > 0 else None,
                after_tick=episode.after_tick,
            )
            cube_pos = plant_cube()[0]  # success on the true cube, at the last tick's end
            if capture.sinks:
                episode.publish(target.read_state().position)  # the last step's end
            for name, count in episode.statuses.items():
                result.statuses[name] = result.statuses.get(name, 0) + count
            if layer.guard.fault:
                result.faults.append((s, layer.guard.fault))
            if clock.late_ticks:
                result.overruns.append((s, clock.late_ticks, clock.max_lateness))
        success = bool(task_obj.is_success(cube_pos, goal))
        result.seeds.append(s)
        result.successes.append(success)
        bar.write(f"episode {i} seed {s}: {'success' if success else 'failure'} (over CAN)")
    scene.close()
    return result
