"""The controller's configuration: frozen dataclasses read by the one TOML loader.

Every component's settings are one frozen dataclass that validates itself in ``__post_init__``
(naming the field and the valid range). :func:`~anthro_stack.tomlio.from_dict` builds nested
dataclasses from a TOML table, rejecting keys that the dataclass does not declare;
:func:`load_controller_config` reads ``controllers/controller.toml`` and a robot file's
tables. No value comes from
environment variables or home files.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field
from pathlib import Path
from typing import Any

from anthro_stack.paths import controller_config_path
from anthro_stack.robot import (
    CONTROLLER_TABLES,
    DEFAULT_ROBOT,
    RobotSpec,
    joint_table,
    load_robot,
    robot_file,
    robot_tables,
)
from anthro_stack.tomlio import (
    ConfigError,
    check_range,
    check_ranges,
    from_dict,
    load_dataclass,
    load_toml,
    ranged,
)

__all__ = [
    "ConfigError", "check_range", "check_ranges", "from_dict", "load_dataclass", "load_toml",
    "ranged",
]  # fmt: skip


@dataclass(frozen=True)
class RatesConfig:
    """Loop rates [Hz]. In training the control rate equals the physics rate.

    Attributes:
        physics: physics step rate of the simulator [Hz] (paper: 240).
        control: command-layer tick rate [Hz] (240 in simulation; 500 or 1000 on hardware).
        policy: policy action rate [Hz] (paper: 12, one action per 20 physics steps).
    """

    physics: float = ranged(240.0, 1.0, 10000.0)
    control: float = ranged(240.0, 1.0, 10000.0)
    policy: float = 12.0

    def __post_init__(self) -> None:
        check_ranges(self, "rates")
        check_range("rates.policy", self.policy, 0.1, self.control)
        ticks = self.control / self.policy
        if abs(ticks - round(ticks)) > 1e-9:
            raise ConfigError(f"rates.control / rates.policy must be an integer, got {ticks}")

    @property
    def ticks_per_action(self) -> int:
        return round(self.control / self.policy)


@dataclass(frozen=True)
class WorkspaceConfig:
    """The box that every hand target is clamped to, in the base frame [m].

    Attributes:
        lower: (x, y, z) lower corner [m]; z keeps the pads above the table top (z = 0).
        upper: (x, y, z) upper corner [m].
    """

    lower: tuple[float, float, float] = ranged(MISSING, -2.0, 2.0, n=3)
    upper: tuple[float, float, float] = ranged(MISSING, -2.0, 2.0, n=3)

    def __post_init__(self) -> None:
        check_ranges(self, "workspace")
        if not all(lo < hi for lo, hi in zip(self.lower, self.upper, strict=True)):
            raise ConfigError("workspace.lower must be below workspace.upper on every axis")


@dataclass(frozen=True)
class TaskRegionConfig:
    """Where the tasks put objects and goals (a subset of the workspace) [m].

    Attributes:
        object_low: (x, y) lower corner of the object/goal region on the table [m].
        object_high: (x, y) upper corner [m].
        goal_height: (min, max) height of Pick-and-Place goals above the table [m]
            (object centre above the cube's resting height).
    """

    object_low: tuple[float, float] = ranged(MISSING, -2.0, 2.0, n=2)
    object_high: tuple[float, float] = ranged(MISSING, -2.0, 2.0, n=2)
    goal_height: tuple[float, float] = ranged(MISSING, 0.0, 0.5, n=2)

    def __post_init__(self) -> None:
        check_ranges(self, "task_region")
        if not (
            self.object_low[0] < self.object_high[0] and self.object_low[1] < self.object_high[1]
        ):
            raise ConfigError("task_region.object_low must be below object_high")
        if not self.goal_height[0] <= self.goal_height[1]:
            raise ConfigError("task_region.goal_height must be (min, max) with min <= max")


@dataclass(frozen=True)
class IKConfig:
    r"""The IK's settings (:mod:`anthro_stack.control.ik`), read from the ``[ik]`` section:
    the command layer solves with them for the robot's working orientation (its robot file's
    ``[orientation]``). A field the section leaves out has its default here.

    Attributes:
        backend: "auto" (pinocchio, then placo if it fails), "pinocchio" or "placo".
        orientation_weight: orientation task weight relative to position [m/rad]; 0 solves
            position only.
        max_iterations: per seed. The layer warm-starts from its last answer every policy
            step, so a partial answer is refined at the next step.
        max_restarts: extra seeds tried when a solve stalls (pinocchio).
        position_tolerance: converged when the position error is below this [m].
        orientation_tolerance: ... and the orientation error below this [rad].
        posture_gain: null-space pull towards the posture per iteration [1] (pinocchio).
        damping: base damping :math:`\lambda_0` of the least-squares step [1].
        dt: time step for PlaCo's velocity limits [s]; the velocity limit bounds each
            iteration's step to ``v_max * dt``.
        seed: seed of the restart configurations (deterministic).
        seed_library: start a cold solve (start pose farther than ``seed_distance`` from the
            target) from the nearest of 4096 stored solutions (pinocchio).
        seed_distance: the pose-feature distance [m] beyond which a start counts as cold.
    """

    backend: str = "auto"
    orientation_weight: float = ranged(0.1, 0.0, 10.0)
    max_iterations: int = ranged(15, 1, 1000)
    max_restarts: int = ranged(1, 0, 100)
    position_tolerance: float = ranged(5e-4, 0.0, 1.0, lo_open=True)
    orientation_tolerance: float = ranged(5e-3, 0.0, math.pi, lo_open=True)
    posture_gain: float = ranged(0.05, 0.0, 1.0)
    damping: float = ranged(1e-3, 0.0, 10.0)
    dt: float = ranged(0.05, 0.0, 1.0, lo_open=True)
    seed: int = ranged(0, 0, 2**32 - 1)
    seed_library: bool = True
    seed_distance: float = ranged(0.05, 0.0, 10.0)

    def __post_init__(self) -> None:
        if self.backend not in ("auto", "pinocchio", "placo"):
            raise ConfigError(f"ik.backend={self.backend!r}; valid: auto, pinocchio, placo")
        check_ranges(self, "ik")


@dataclass(frozen=True)
class JointLimitsConfig:
    """Motion limits of the commanded joints (the arm's and the gripper's), derived from the
    URDF's velocity limits ``v_urdf``: one factor per quantity (the robot file's ``[limits]``;
    the limits themselves: :meth:`ControllerConfig.max_velocity` and the two after it).

    Attributes:
        position_margin: distance kept from each URDF position limit [rad or m], (arm, hand).
        velocity_factor: max velocity = this x ``v_urdf`` (headroom for tracking) [1].
        acceleration_rate: max acceleration = this x max velocity [1/s] (4: full speed in
            0.25 s).
        jerk_rate: max jerk = this x max acceleration [1/s].
        planning_fraction: the shares of max velocity, acceleration and jerk that Ruckig plans
            with; the guard enforces the full limits on what it writes, so the headroom keeps
            it from stepping in on a normal plan (its finite-difference state lags the plan
            slightly) and, for jerk, leaves room for the motor's tracking.
    """

    position_margin: tuple[float, float] = ranged(MISSING, 0.0, 0.2, n=2)
    velocity_factor: float = ranged(MISSING, 0.0, 1.0, lo_open=True)
    acceleration_rate: float = ranged(MISSING, 0.0, 100.0, lo_open=True)
    jerk_rate: float = ranged(MISSING, 0.0, 1000.0, lo_open=True)
    planning_fraction: tuple[float, float, float] = ranged(MISSING, 0.0, 1.0, lo_open=True, n=3)

    def __post_init__(self) -> None:
        check_ranges(self, "limits")


@dataclass(frozen=True)
class ClearanceConfig:
    """Whole-arm clearance (see :mod:`anthro_stack.control.clearance`): points on the
    collision shapes of ``links`` (read from the URDF) are kept at or above the floor
    ``table_height + min_height`` in every commanded configuration and along the planned
    (jerk-limited) path to it.

    Attributes:
        enabled: run the clearance step after the IK (off: the hand target's box only).
        table_height: where the robot believes the table top is, base frame z [m].
        min_height: clearance of every point above the table top [m].
        links: URDF links whose collision boxes (corners) and cylinders (end rims) are kept
            clear.
        path_step: the time between two checked samples of a plan [s]; every plan is
            checked to its end, which the fallback to the previous target relies on.
        path_bisections: halvings of the target's step when pulling a target back.
        path_check_stride: the check's first pass takes every this-many-th sample and the
            end, the rest only if those pass (a plan that crosses a floor mostly shows it there).
        tolerance: a point this far below the floor still counts as clear [m].
        band: points less than this above the floor enter the QP as constraints [m].
        regularization: weight of |dq|^2 beside the hand task in the QP [m^2/rad^2].
        max_iterations: QP re-linearizations per target.
        object_links: links (of ``links``) whose points and boxes keep off the task's object
            from above (:meth:`anthro_stack.control.clearance.Clearance.keepout`): what starts
            a command ``object_min_height`` above the object's top stays over it while it is
            over its footprint (no landing on the cube; pads that grasp or push it from the
            side start lower and are unaffected). Empty: off (the object is ignored).
        object_margin: how far the footprint reaches beyond the object's sides [m].
        object_min_height: where the points that keep off the object are aimed, above its top
            [m]; they are refused only below the top itself.
        link_margins: per link, how much the sample points of its collision shapes are grown
            on every side [m]: they keep that much more off the table (and off the object from
            above); the exact test of the boxes against the object uses the URDF's boxes, and
            PyBullet's shapes are not changed.
        free_hand_link_margins: more such margins, only where the task lets the hand open
            (pick-and-place; Push holds its pads closed and keeps ``link_margins`` alone) [m];
            :meth:`margins`.
        object_resting_height: the keep-out holds for an object resting on the table: one whose
            bottom is at most this above ``table_height`` [m]. A lifted object is in the hand,
            and a keep-out that moved with it would push the hand up after it without end.
    """

    links: tuple[str, ...]
    object_links: tuple[str, ...]
    enabled: bool = True
    table_height: float = ranged(0.0, -0.5, 0.5)
    min_height: float = ranged(0.0, -0.01, 0.1)
    path_step: float = ranged(0.025, 0.0, 1.0, lo_open=True)
    path_bisections: int = ranged(5, 0, 30)
    path_check_stride: int = ranged(8, 1, 1000)
    tolerance: float = ranged(5e-4, 0.0, 0.01, lo_open=True)
    band: float = ranged(0.03, 0.0, 0.5)
    regularization: float = ranged(1e-4, 0.0, 1.0, lo_open=True)
    max_iterations: int = ranged(4, 1, 50)
    object_margin: float = ranged(0.0, 0.0, 0.1)
    object_min_height: float = ranged(0.003, 0.0, 0.1)
    object_resting_height: float = ranged(0.01, 0.0, 0.1)
    link_margins: dict[str, float] = field(default_factory=dict)
    free_hand_link_margins: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_ranges(self, "clearance")
        if not self.links:
            raise ConfigError("clearance.links must name at least one link")
        for name in ("link_margins", "free_hand_link_margins"):
            for link, margin in getattr(self, name).items():
                if link not in self.links:
                    raise ConfigError(
                        f"clearance.{name}: {link} not in clearance.links ({', '.join(self.links)})"
                    )
                if not (math.isfinite(margin) and 0.0 <= margin <= 0.02):
                    raise ConfigError(
                        f"clearance.{name}.{link} must be in [0, 0.02] m, got {margin}"
                    )
        stray = [link for link in self.object_links if link not in self.links]
        if stray:
            raise ConfigError(
                f"clearance.object_links: {', '.join(stray)} not in clearance.links "
                f"({', '.join(self.links)})"
            )

    def margins(self, hand_free: bool) -> dict[str, float]:
        """Each grown link's margin [m]: ``link_margins``, and where the task lets the hand
        open (``hand_free``) ``free_hand_link_margins`` added to them."""
        out = dict(self.link_margins)
        if hand_free:
            for link, margin in self.free_hand_link_margins.items():
                out[link] = out.get(link, 0.0) + margin
        return out


@dataclass(frozen=True)
class GuardConfig:
    """Safety guard timing.

    Attributes:
        command_timeout: no new policy action for longer than this -> stop and hold [s].
        feedback_timeout: no fresh joint state for longer than this -> fault and stop [s].
        tolerance: slack on the per-tick checks for floating-point round-off [1, relative].
        feedback_position_margin: a measured position further than this outside the guard's
            position bounds cannot be true (the stream never goes there) -> ``FAULT_FEEDBACK``
            [rad (arm), m (hand)].
        max_tracking_error: the collision/following-error reflex: a measured position further
            than this from the last written command (a collision, a blocked joint, a motor
            moved by something else) -> controlled stop and ``FAULT_FEEDBACK`` [rad (arm),
            m (hand)].
    """

    max_tracking_error: tuple[float, float] = ranged(MISSING, 0.0, 10.0, lo_open=True, n=2)
    command_timeout: float = ranged(0.25, 0.001, 10.0)
    feedback_timeout: float = ranged(0.05, 0.001, 10.0)
    tolerance: float = ranged(1e-6, 0.0, 0.01)
    feedback_position_margin: tuple[float, float] = ranged((0.1, 0.02), 0.0, 1.0, lo_open=True, n=2)

    def __post_init__(self) -> None:
        check_ranges(self, "guard")


#: How a clip limit acts on a policy action (see :class:`ClipSchedule`).
ACTION_MODES = ("scale", "clip")
#: how a policy's action meets the clip limit unless a schedule or a policy says otherwise
DEFAULT_ACTION_MODE = "scale"
#: The clip limit an env, a command layer or the scripted expert starts with when none is given
#: [m per policy step]: the paper's initial +-0.5 m. Schedules that narrow it live in the
#: training presets (``[schedule]``), which travel in a policy's metadata.
DEFAULT_CLIP_LIMIT = 0.5
#: Policy steps per episode of the anthro envs (their time limit: truncation, never termination)
MAX_EPISODE_STEPS = 150
#: The largest clip limit anything accepts [m per policy step]
MAX_CLIP_LIMIT = 1.0


def check_clip_limit(limit: float) -> float:
    """``limit`` as a float if it is a valid clip limit, (0, MAX_CLIP_LIMIT] m per policy step;
    else a ValueError naming the range."""
    if not (math.isfinite(limit) and 0 < limit <= MAX_CLIP_LIMIT):
        raise ValueError(f"clip limit must be in (0, {MAX_CLIP_LIMIT}] m per step, got {limit}")
    return float(limit)


@dataclass(frozen=True)
class ClipSchedule:
    """Action Clip Scaling: the clip limit per epoch (paper eq. 8 and section 5.2).

    Attributes:
        limits: clip limits [m per policy step], one per stage.
        starts: first epoch of each stage; ``starts[0]`` must be 0.
        mode: how the limit acts on the policy's action (:data:`ACTION_MODES`): ``"scale"`` -
            the action in [-1, 1] is multiplied by the limit (a stored action changes its
            meaning in metres when the limit changes); ``"clip"`` - the paper's eq. 8: the
            action is in metres and the limit clips it (a stored action keeps its meaning).
    """

    limits: tuple[float, ...] = (DEFAULT_CLIP_LIMIT,)
    starts: tuple[int, ...] = (0,)
    mode: str = DEFAULT_ACTION_MODE

    def __post_init__(self) -> None:
        if self.mode not in ACTION_MODES:
            raise ConfigError(f"schedule.mode={self.mode!r}; valid: {', '.join(ACTION_MODES)}")
        if len(self.limits) != len(self.starts) or not self.limits:
            raise ConfigError("schedule.limits and schedule.starts must be non-empty, equal length")
        if self.starts[0] != 0 or list(self.starts) != sorted(set(self.starts)):
            raise ConfigError("schedule.starts must begin at 0 and increase strictly")
        for i, lim in enumerate(self.limits):
            check_range(f"schedule.limits[{i}]", lim, 0.0, MAX_CLIP_LIMIT, lo_open=True)

    def limit(self, epoch: int) -> float:
        """The clip limit [m per policy step] in force at ``epoch``."""
        if epoch < 0:
            raise ValueError(f"epoch must be >= 0, got {epoch}")
        current = self.limits[0]
        for start, lim in zip(self.starts, self.limits, strict=True):
            if epoch >= start:
                current = lim
        return current


@dataclass(frozen=True)
class ControllerConfig:
    """The command layer's configuration for one robot: ``controllers/controller.toml`` with
    the robot file's tables laid over it (:func:`load_controller_config`).

    Attributes:
        robot: the robot (:class:`~anthro_stack.robot.RobotSpec`). workspace, task_region,
            limits, clearance, guard: tables every robot file has (the guard's
            ``max_tracking_error`` and the clearance's links; the rest of those two tables is
            the shared file's); rates, ik: the shared file's.
    """

    robot: RobotSpec
    workspace: WorkspaceConfig
    task_region: TaskRegionConfig
    limits: JointLimitsConfig
    clearance: ClearanceConfig
    guard: GuardConfig
    rates: RatesConfig = field(default_factory=RatesConfig)
    ik: IKConfig = field(default_factory=IKConfig)

    # The limits are rounded to 12 decimals: a factor's binary rounding (0.8 x 3.0 is
    # 2.4000000000000004) does not leak into the limiter, which compares exactly.
    @property
    def max_velocity(self) -> tuple[float, ...]:
        """Per commanded joint (``robot.commanded``) [rad/s, gripper m/s]: ``velocity_factor``
        times the URDF's."""
        urdf = joint_table(self.robot).max_velocity(self.robot.commanded)
        return tuple(round(float(self.limits.velocity_factor * v), 12) for v in urdf)

    @property
    def max_acceleration(self) -> tuple[float, ...]:
        """Per commanded joint [rad/s^2, gripper m/s^2]."""
        return tuple(round(self.limits.acceleration_rate * v, 12) for v in self.max_velocity)

    @property
    def max_jerk(self) -> tuple[float, ...]:
        """Per commanded joint [rad/s^3, gripper m/s^3]."""
        return tuple(round(self.limits.jerk_rate * a, 12) for a in self.max_acceleration)


def _merged(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``over``'s keys in their place (tables merged key by key)."""
    out = dict(base)
    for key, value in over.items():
        both = isinstance(value, dict) and isinstance(out.get(key), dict)
        out[key] = _merged(out[key], value) if both else value
    return out


def controller_table(path: Path | None = None, robot: str = DEFAULT_ROBOT) -> dict[str, Any]:
    """The raw table :func:`load_controller_config` builds its :class:`ControllerConfig`
    from: ``controllers/controller.toml`` (or ``path``, and the file it names as its ``base``),
    ``robot``'s tables (:data:`~anthro_stack.robot.CONTROLLER_TABLES`) laid over it key by
    key, the variant's own keys over those, and ``robot`` (its checked
    :class:`~anthro_stack.robot.RobotSpec`)."""
    path = controller_config_path() if path is None else path
    spec = load_robot(robot)
    data = load_toml(path)
    own: dict[str, Any] = {}
    if "base" in data:
        own = data
        data = load_toml(controller_config_path(str(own.pop("base"))))
    data = _merged(data, robot_tables(robot_file(robot), CONTROLLER_TABLES))
    return {**_merged(data, own), "robot": spec}


def load_controller_config(
    path: Path | None = None, robot: str = DEFAULT_ROBOT
) -> ControllerConfig:
    """The :class:`ControllerConfig` of ``robot`` (a name in ``controllers/robots``):
    ``controllers/controller.toml`` (or ``path``) with the robot file's tables laid over it
    (:func:`controller_table`); an error is one line naming both files and the key.

    A controller file may start from another: ``base = "controller"`` takes that file's
    settings (a name in ``controllers/``) and the file's own keys replace them and the robot's,
    so a variant states only what differs."""
    path = controller_config_path() if path is None else path
    table = controller_table(path, robot)
    try:
        return from_dict(ControllerConfig, table)
    except ConfigError as exc:
        raise ConfigError(f"{path} + {robot_file(robot)}: {exc}") from exc
