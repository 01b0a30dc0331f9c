"""What the 3D view shows, one policy step at a time, and the file that keeps it.

A :class:`ViewStep` is read from the state the per-tick path already has after a policy step
(the arm's joints, what the guard last wrote, the command layer's joint target, the action's
hand target, the cube, the goal, the step's worst status and reward), at the step's boundary
(:mod:`anthro_stack.view.capture`); nothing inside the ticks is added for the view. A
:class:`Recording` is a run's steps plus every tick's written command, as one ``.npz`` of plain
arrays (no pickles), written atomically and checked whole when read: a file that is not a
recording, or whose arrays disagree in shape or kind, raises :class:`RecordingError` and nothing
of it is used.

Units: rad, m (base frame); the cube's quaternion is (x, y, z, w), as PyBullet's.
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from anthro_stack.fileio import atomic_path
from anthro_stack.robot import DEFAULT_ROBOT, load_robot
from anthro_stack.types import Status

#: the file format's version (``meta["format"]``)
FORMAT = 2
#: columns sized by the robot's commanded joints (``meta["joints"]``); ``J`` in their shapes
J = -1


class RecordingError(ValueError):
    """A file that is not a readable recording of this format."""


@dataclass(frozen=True)
class ViewStep:
    """One policy step as the view draws it.

    Attributes:
        episode: index of the episode in its run; seed: its reset seed; step: 0-based policy
            step within it (the state after that step's ticks).
        measured: (J,) the robot's commanded joints [rad, m]: PyBullet's state in simulation,
            the CAN feedback over CAN; commanded: (J,) what the safety guard last wrote;
            joint_target: (J,) the command layer's joint target of the action.
        hand_target: (3,) the action's hand target after the clip and the workspace box [m]
            (NaN for a refused action).
        cube: (7,) the cube's position [m] and quaternion (x, y, z, w); goal: (3,) [m].
        status: the worst :class:`~anthro_stack.types.Status` of the step's ticks.
        clip_limit: the action clip limit in force [m per step]; success: the task solved now.
        reward: the step's reward (the task's sparse -1/0, as the run counts it).
        fault: the guard's latched fault ("" for none).
        ticks: (k, J) the commands the guard wrote during this step, one row per tick (empty
            where the run did not log them: the live view gets none).
    """

    episode: int
    seed: int
    step: int
    measured: np.ndarray
    commanded: np.ndarray
    joint_target: np.ndarray
    hand_target: np.ndarray
    cube: np.ndarray
    goal: np.ndarray
    status: Status
    clip_limit: float
    success: bool
    reward: float = 0.0
    fault: str = ""
    ticks: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))


#: the float fields of a step in :func:`pack`'s array, in order, with their sizes
_PACKED = (("measured", J), ("commanded", J), ("joint_target", J),
           ("hand_target", 3), ("cube", 7), ("goal", 3))  # fmt: skip


Packed = tuple[tuple[int, int, int, int, bool, float, float, str], np.ndarray]


def pack(step: ViewStep) -> Packed:
    """``step`` without its ticks as a tuple of scalars and one float array: what the live view's
    queue carries (one array pickles in a fraction of the time of six)."""
    floats = np.concatenate([getattr(step, name) for name, _ in _PACKED])
    head = (step.episode, step.seed, step.step, int(step.status), step.success,
            step.clip_limit, step.reward, step.fault)  # fmt: skip
    return head, floats


def unpack(packed: Packed) -> ViewStep:
    """The step :func:`pack` packed (without its ticks)."""
    (episode, seed, step, status, success, clip_limit, reward, fault), floats = packed
    joints = (len(floats) - sum(n for _, n in _PACKED if n != J)) // 3
    fields, i = {}, 0
    for name, n in _PACKED:
        n = joints if n == J else n
        fields[name] = floats[i : i + n]
        i += n
    return ViewStep(
        episode=episode, seed=seed, step=step, status=Status(status), success=success,
        clip_limit=clip_limit, reward=reward, fault=fault, ticks=np.zeros((0, joints)),
        **fields,
    )  # fmt: skip


#: the per-step arrays of a file: name -> (columns per step, dtype); () for a scalar column
_COLUMNS: dict[str, tuple[tuple[int, ...], str]] = {
    "episode": ((), "int64"),
    "seed": ((), "int64"),
    "step": ((), "int64"),
    "measured": ((J,), "float64"),
    "commanded": ((J,), "float64"),
    "joint_target": ((J,), "float64"),
    "hand_target": ((3,), "float64"),
    "cube": ((7,), "float64"),
    "goal": ((3,), "float64"),
    "status": ((), "int64"),
    "clip_limit": ((), "float64"),
    "success": ((), "bool"),
    "reward": ((), "float64"),
}


@dataclass(frozen=True)
class Recording:
    """A run's view steps as columns (:data:`_COLUMNS`, one row per step), the faults as
    strings, every tick's written command (``ticks``, rows ``tick_start[i]:tick_start[i+1]``
    belong to step ``i``) and ``meta`` (task, policy, target, rates, joint names)."""

    columns: dict[str, np.ndarray]
    faults: tuple[str, ...]
    ticks: np.ndarray
    tick_start: np.ndarray
    meta: dict[str, Any]

    def __len__(self) -> int:
        return int(self.columns["step"].shape[0])

    def __getitem__(self, i: int) -> ViewStep:
        c = self.columns
        return ViewStep(
            episode=int(c["episode"][i]),
            seed=int(c["seed"][i]),
            step=int(c["step"][i]),
            measured=c["measured"][i],
            commanded=c["commanded"][i],
            joint_target=c["joint_target"][i],
            hand_target=c["hand_target"][i],
            cube=c["cube"][i],
            goal=c["goal"][i],
            status=Status(int(c["status"][i])),
            clip_limit=float(c["clip_limit"][i]),
            success=bool(c["success"][i]),
            reward=float(c["reward"][i]),
            fault=self.faults[i],
            ticks=self.ticks[self.tick_start[i] : self.tick_start[i + 1]],
        )

    def __iter__(self) -> Iterator[ViewStep]:
        return (self[i] for i in range(len(self)))


class Recorder:
    """Collects a run's view steps (a sink of :func:`anthro_stack.deploy.run`) and writes
    them to ``path`` at :meth:`close` (atomically: the file is whole or absent)."""

    def __init__(self, path: Path | str, meta: dict[str, Any]) -> None:
        self.path = Path(path)
        robot = load_robot(str(meta.get("robot", DEFAULT_ROBOT)))
        self.meta = {**meta, "format": FORMAT, "joints": list(robot.commanded)}
        self.joints = len(robot.commanded)
        self.steps: list[ViewStep] = []

    def publish(self, step: ViewStep) -> None:
        self.steps.append(step)

    def recording(self) -> Recording:
        steps, n = self.steps, self.joints
        columns = {
            name: np.array([getattr(s, name) for s in steps], dtype=dtype).reshape(
                (len(steps), *_shape(shape, n))
            )
            for name, (shape, dtype) in _COLUMNS.items()
        }
        counts = [len(s.ticks) for s in steps]
        ticks = np.concatenate([s.ticks.reshape(-1, n) for s in steps] or [np.zeros((0, n))])
        start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        return Recording(columns, tuple(s.fault for s in steps), ticks, start, self.meta)

    def close(self) -> None:
        save_recording(self.path, self.recording())


def save_recording(path: Path | str, rec: Recording) -> None:
    """``rec`` as a compressed ``.npz`` at ``path`` (atomic)."""
    arrays = {f"col_{k}": v for k, v in rec.columns.items()}
    arrays["faults"] = np.array(rec.faults, dtype=np.str_)
    arrays["ticks"] = np.asarray(rec.ticks, dtype=np.float32)  # the written stream, ~1e-7 rad
    arrays["tick_start"] = rec.tick_start
    arrays["meta"] = np.array(json.dumps(rec.meta))
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, **arrays)  # type: ignore[arg-type]


def _shape(shape: tuple[int, ...], joints: int) -> tuple[int, ...]:
    """A column's per-step shape with :data:`J` as ``joints``."""
    return tuple(joints if d == J else d for d in shape)


#: the array kinds (numpy ``dtype.kind``) a column may have, by its declared dtype
_KINDS = {"int64": "iu", "float64": "fiu", "bool": "b"}


def load_recording(path: Path | str) -> Recording:
    """The recording in ``path``, checked whole (:class:`RecordingError` otherwise)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise RecordingError(f"{path}: not a recording ({exc})") from exc
    try:
        meta = json.loads(str(data["meta"]))
        if not isinstance(meta, dict) or meta.get("format") != FORMAT:
            got = meta.get("format") if isinstance(meta, dict) else meta
            raise RecordingError(f"{path}: format {got!r}, this reader: {FORMAT}")
        columns = {k: data[f"col_{k}"] for k in _COLUMNS}
        faults = tuple(str(x) for x in data["faults"])
        ticks, start = data["ticks"], data["tick_start"]
    except (KeyError, json.JSONDecodeError) as exc:
        raise RecordingError(f"{path}: not a recording (missing {exc})") from exc
    n = columns["step"].shape[0]
    joints = meta.get("joints")
    if not isinstance(joints, list) or not joints:
        raise RecordingError(f"{path}: meta names no joints")
    for name, (shape, dtype) in _COLUMNS.items():
        col, want = columns[name], (n, *_shape(shape, len(joints)))
        if col.shape != want or col.dtype.kind not in _KINDS[dtype]:
            raise RecordingError(
                f"{path}: column {name} is {col.dtype} {col.shape}, expected {dtype} {want}"
            )
    if ticks.dtype.kind not in "fiu" or start.dtype.kind not in "iu":
        raise RecordingError(f"{path}: ticks ({ticks.dtype}) or tick_start ({start.dtype})")
    if len(faults) != n or start.shape != (n + 1,) or ticks.ndim != 2:
        raise RecordingError(f"{path}: faults, tick_start or ticks do not match {n} steps")
    if start[0] != 0 or np.any(np.diff(start) < 0) or start[-1] != ticks.shape[0]:
        raise RecordingError(f"{path}: tick_start is not an index of the {len(ticks)} ticks")
    known = {int(s) for s in Status}
    if ticks.shape[1] != len(joints) or not set(columns["status"].tolist()) <= known:
        raise RecordingError(f"{path}: ticks of {ticks.shape[1]} joints or an unknown status")
    return Recording(columns, faults, ticks.astype(np.float64), start.astype(np.int64), meta)
