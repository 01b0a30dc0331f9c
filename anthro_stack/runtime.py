"""The robot-side runtime: an exported ONNX policy behind the command layer, without torch.

:class:`OnnxPolicy` loads ``policy.onnx`` with onnxruntime and refuses a model whose inputs,
outputs or metadata do not match what this runtime expects (dimensions, keys, layout version)
or a corrupt file. :class:`ObservationBuilder` (the env's own, from
:mod:`anthro_stack.envs.observation`) assembles the observation from a target's joint state and
an object estimate, computing the hand's pose and velocity by kinematics (so it works on any
target, CAN included). This module never imports torch.
"""

from __future__ import annotations

import contextlib
import gc
import json
import os
import sys
import time
import warnings
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from anthro_stack.config import ACTION_MODES, DEFAULT_ACTION_MODE
from anthro_stack.envs.layout import LAYOUT_VERSION, observation_fields, slices
from anthro_stack.envs.observation import ObservationBuilder
from anthro_stack.robot import RobotSpec, load_robot, robot_identity
from anthro_stack.tomlio import ConfigError

__all__ = [
    "ObservationBuilder",
    "OnnxPolicy",
    "Policy",
    "PolicyLoadError",
    "RealTimeLoop",
    "TickClock",
    "realtime",
]


class Policy(Protocol):
    """What a deployment runs: an exported policy or the scripted expert.

    Attributes: ``clip_limit`` [m per policy step] and ``action_mode`` ("scale" or "clip") tell
    the command layer how its actions become metres; ``command_state``: it observes the
    command layer's state too; ``robot``: the robot it acts for.
    """

    clip_limit: float
    action_mode: str
    command_state: bool
    robot: RobotSpec

    def reset(self) -> None:
        """A new episode begins."""

    def act_obs(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        """Action in [-1, 1]^4 for a goal-env observation (``observation``,
        ``achieved_goal``, ``desired_goal``)."""
        ...


class TickClock:
    """The pacing of a real-time host loop: :meth:`wait` returns at the next tick, every
    ``dt`` seconds (sleeping, then spinning the last ``spin`` seconds for precision). Ticks keep
    their phase while they are on time; a tick more than one period late restarts the schedule
    from itself, so lost time is never made up by a burst of back-to-back ticks. Such overruns
    are counted (``late_ticks``, the worst lateness ``max_lateness`` [s]): a host loop that
    stalls shows it, whatever the target makes of the gap."""

    def __init__(self, dt: float, spin: float = 0.0002) -> None:
        self.dt, self.spin = dt, spin
        self.next_tick = time.perf_counter()
        self.late_ticks = 0
        self.max_lateness = 0.0

    def wait(self, period: float | None = None) -> float:
        """Block until the tick; the one after comes ``period`` (default ``dt``) later.
        Returns the time of this tick [s, perf_counter]."""
        while True:
            now = time.perf_counter()
            if now >= self.next_tick:
                break
            time.sleep(max(0.0, self.next_tick - now - self.spin))
        late = now - self.next_tick
        base = self.next_tick
        if late > self.dt:
            base = now
            self.late_ticks += 1
            self.max_lateness = max(self.max_lateness, late)
        self.next_tick = base + (self.dt if period is None else period)
        return now


REQUIRED_KEYS = (
    "format", "task", "layout_version", "layout", "network", "action", "rates", "robot",
)  # fmt: skip


#: the interpreter's thread switch interval inside :func:`realtime` [s]
SWITCH_INTERVAL = 1e-4
#: the SCHED_FIFO priority of a real-time section (1-99; low: above every normal process,
#: below the kernel's own real-time threads)
RT_PRIORITY = 10


def _raise_priority() -> tuple[int, Any] | None:
    """SCHED_FIFO at :data:`RT_PRIORITY` for the calling thread (threads it starts after
    inherit it); returns the policy to restore, or None (with a warning) where the system does
    not allow it."""
    try:
        before = (os.sched_getscheduler(0), os.sched_getparam(0))
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(RT_PRIORITY))
    except (AttributeError, PermissionError, OSError) as exc:
        warnings.warn(
            f"real-time priority refused ({exc}): the host loop runs at normal priority and "
            "is late under load (grant CAP_SYS_NICE, or rtprio in /etc/security/limits.conf)",
            RuntimeWarning,
            stacklevel=4,  # the caller of the ``with realtime()``
        )
        return None
    return before


@contextlib.contextmanager
def realtime() -> Iterator[None]:
    """A real-time section for a host loop that shares its process with a mock rig thread: the
    interpreter's thread switch interval drops from 5 ms to 0.1 ms (else a rig thread holding the
    GIL delays a control tick by a whole slice; a real rig is another machine) and the garbage
    collector is off (collected and frozen before; a full collection can take milliseconds), and the
    thread runs at SCHED_FIFO priority where the system allows it (:data:`RT_PRIORITY`; threads
    started inside inherit it, a mock rig's among them), so other processes rarely delay its ticks
    (docs/can_hil.md has the measurement). Nested inside another such section it changes nothing: a
    caller that starts a mock rig enters it first, so the collection happens before the rig's clock
    runs (a collection of a large heap would otherwise delay the motors' enable past a scenario's
    fault time)."""
    if not gc.isenabled() and sys.getswitchinterval() <= SWITCH_INTERVAL:
        yield
        return
    previous = sys.getswitchinterval()
    sys.setswitchinterval(SWITCH_INTERVAL)
    gc.collect()
    gc.freeze()
    was_enabled = gc.isenabled()
    gc.disable()
    policy = None
    try:
        policy = _raise_priority()
        yield
    finally:
        if policy is not None:
            os.sched_setscheduler(0, *policy)
        if was_enabled:
            gc.enable()
        gc.unfreeze()
        sys.setswitchinterval(previous)


class Ticking(Protocol):
    """What the loop drives: a command layer (:class:`~anthro_stack.command.CommandLayer`)."""

    def start(self) -> Any: ...

    def tick(self) -> Any: ...


class RealTimeLoop:
    """The host's real-time loop, shared by deployment and the HIL scenarios: one episode
    (:meth:`run`) starts the layer at the measured state, then every ``dt`` seconds of wall
    clock ticks it (:class:`TickClock`: no burst after a late tick; overruns counted), with a
    new policy action before every ``ticks_per_action``-th tick, all inside :func:`realtime`.

    Hooks, each optional: ``act()`` on action ticks; ``period()`` the time to the next tick
    [s] (a host loop's jitter; default ``dt``); ``before_tick(t)`` and ``after_tick(t,
    status)`` around each tick, ``t`` the tick's time [s since the episode's start]."""

    def __init__(self, layer: Ticking, dt: float, ticks_per_action: int) -> None:
        if not dt > 0 or ticks_per_action < 1:
            raise ValueError(
                f"RealTimeLoop needs dt > 0 s and ticks_per_action >= 1, got {dt}, "
                f"{ticks_per_action}"
            )
        self.layer, self.dt, self.ticks_per_action = layer, dt, ticks_per_action
        #: the last episode's clock (its overruns), set by :meth:`run`
        self.clock: TickClock | None = None

    def run(
        self,
        ticks: int,
        act: Callable[[], object] | None = None,
        *,
        period: Callable[[], float] | None = None,
        before_tick: Callable[[float], None] | None = None,
        after_tick: Callable[[float, Any], None] | None = None,
    ) -> TickClock:
        """One episode of ``ticks`` ticks; returns its clock (``late_ticks``,
        ``max_lateness``)."""
        with realtime():
            self.layer.start()
            self.clock = clock = TickClock(self.dt)
            start = clock.next_tick
            for k in range(ticks):
                if act is not None and k % self.ticks_per_action == 0:
                    act()
                now = clock.wait(None if period is None else period()) - start
                if before_tick is not None:
                    before_tick(now)
                status = self.layer.tick()
                if after_tick is not None:
                    after_tick(now, status)
        return clock


class PolicyLoadError(ValueError):
    """An exported policy that this runtime cannot run safely."""


class OnnxPolicy:
    """``act(observation, desired_goal) -> action`` from ``folder/policy.onnx``, for the robot
    it was trained for (``robot``: the one it will drive, default the robot its metadata names;
    another robot, or the same name with another joint table, is refused in one line)."""

    def __init__(self, folder: Path, robot: RobotSpec | None = None) -> None:
        import onnx
        import onnxruntime as ort

        path = Path(folder) / "policy.onnx"
        if not path.is_file():
            raise PolicyLoadError(f"no policy.onnx in {folder}; run `anthro-stack export`")
        try:
            model = onnx.load(str(path))
            onnx.checker.check_model(model)
        except Exception as exc:  # onnx raises DecodeError, ValidationError, ...
            raise PolicyLoadError(f"{path} is corrupt: {exc}") from exc
        raw = {p.key: p.value for p in model.metadata_props}
        missing = [k for k in REQUIRED_KEYS if k not in raw]
        if missing:
            raise PolicyLoadError(f"{path}: metadata lacks {', '.join(missing)}")
        meta: dict[str, Any] = {}
        for k, v in raw.items():
            try:
                meta[k] = json.loads(v)
            except json.JSONDecodeError:
                meta[k] = v
        json_path = Path(folder) / "policy.json"
        if json_path.is_file():
            # policy.json and the ONNX metadata are written from the same dict; a folder
            # where they differ was edited or mixed from two exports: run neither.
            try:
                side = json.loads(json_path.read_text())
            except json.JSONDecodeError as exc:
                raise PolicyLoadError(f"{json_path} is corrupt: {exc}") from exc
            differ = sorted(k for k in set(side) | set(meta) if side.get(k) != meta.get(k))
            if differ:
                raise PolicyLoadError(
                    f"{json_path} and {path} disagree on {', '.join(differ)}; re-export the "
                    "policy (`anthro-stack export`)"
                )
        trained = meta["robot"]
        if robot is None:
            try:
                robot = load_robot(str(trained.get("name")))
            except ConfigError as exc:
                raise PolicyLoadError(f"{path}: trained for a robot not installed: {exc}") from None
        here = robot_identity(robot)
        if trained != here:
            raise PolicyLoadError(
                f"{path}: trained for robot {trained.get('name')!r} (joint table "
                f"{str(trained.get('joints_sha256'))[:12]}), this runtime drives {here['name']!r} "
                f"({here['joints_sha256'][:12]})"
            )
        if int(meta["layout_version"]) != LAYOUT_VERSION:
            raise PolicyLoadError(
                f"{path}: observation layout v{meta['layout_version']}, this "
                f"runtime reads v{LAYOUT_VERSION}; re-export the policy"
            )
        self.meta = meta
        self.robot = robot
        self.task = str(meta["task"])
        #: the policy reads the command layer's state too (layout option ``command_state``)
        self.command_state = bool(meta["layout"].get("command_state", False))
        fields = observation_fields(self.task, self.command_state)
        self.n_obs = sum(f.size for f in fields)
        expected = [
            {"name": f.name, "start": sl.start, "stop": sl.stop}
            for f, sl in zip(fields, slices(fields).values(), strict=True)
        ]
        got = [{k: d[k] for k in ("name", "start", "stop")} for d in meta["layout"]["observation"]]
        if got != expected:
            raise PolicyLoadError(f"{path}: observation layout differs from this runtime's")
        # One thread, sequential, no spinning: a batch-1 MLP gains nothing from a thread pool
        # and the control loop must not compete with one.
        options = ort.SessionOptions()
        options.intra_op_num_threads = 1
        options.inter_op_num_threads = 1
        options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
        options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
        options.add_session_config_entry("session.intra_op.allow_spinning", "0")
        self.session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
        inputs, outputs = self.session.get_inputs(), self.session.get_outputs()
        if len(inputs) != 1 or inputs[0].shape[-1] != self.n_obs + 3:
            raise PolicyLoadError(
                f"{path}: input shape {[i.shape for i in inputs]}, expected "
                f"(batch, {self.n_obs + 3})"
            )
        if len(outputs) != 1 or outputs[0].shape[-1] != 4:
            raise PolicyLoadError(
                f"{path}: output shape {[o.shape for o in outputs]}, expected (batch, 4)"
            )
        self.input_name = inputs[0].name
        self.output_name = outputs[0].name
        self.clip_limit = float(meta["action"]["clip_limit"])
        #: how clip_limit acts on the action: "scale" (older policies) or "clip"
        self.action_mode = str(meta["action"].get("mode", DEFAULT_ACTION_MODE))
        if self.action_mode not in ACTION_MODES:
            raise PolicyLoadError(
                f"{path}: action.mode={self.action_mode!r}; valid: {', '.join(ACTION_MODES)}"
            )
        # Input and output bound once to fixed buffers (IO binding): each call then only
        # copies the observation in and runs, ~1/3 less overhead than session.run here.
        self._x = np.zeros((1, self.n_obs + 3), np.float32)
        self._y = np.zeros((1, 4), np.float32)
        self._binding = self.session.io_binding()
        self._binding.bind_ortvalue_input(
            self.input_name, ort.OrtValue.ortvalue_from_numpy(self._x)
        )
        self._binding.bind_ortvalue_output(
            self.output_name, ort.OrtValue.ortvalue_from_numpy(self._y)
        )

    def reset(self) -> None:
        """A new episode: nothing to forget (the network has no state)."""

    def act_obs(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        return self.act(obs["observation"], obs["desired_goal"])

    def act(self, observation: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        """Action in [-1, 1]^4 for one observation (raw SI values, layout of the metadata)."""
        if observation.shape != (self.n_obs,) or desired_goal.shape != (3,):
            raise ValueError(
                f"observation must have shape ({self.n_obs},) and goal (3,), got "
                f"{observation.shape} and {desired_goal.shape}"
            )
        self._x[0, : self.n_obs] = observation
        self._x[0, self.n_obs :] = desired_goal
        self.session.run_with_iobinding(self._binding)
        return self._y[0].copy()
