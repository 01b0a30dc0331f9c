"""The observation layout, defined once: names, slices, units and frames.

The export issue embeds :func:`layout_dict` in exported policies; the runtime rebuilds the
observation from it. All vectors are in the world frame (= the arm's base frame: origin at the
pedestal foot on the table top, x forward, z up). Euler angles are PyBullet's
(roll, pitch, yaw), extrinsic x-y-z. Policy input = ``observation`` followed by
``desired_goal`` (Push: 27 + 3 = 30, the paper's 30; Pick-and-Place adds the hand opening).
"""

from __future__ import annotations

from dataclasses import dataclass

#: Bump when the meaning or order of any field changes; the runtime refuses other versions.
LAYOUT_VERSION = 1


@dataclass(frozen=True)
class Field:
    name: str
    size: int
    unit: str
    description: str


_COMMON = (
    Field("ee_position", 3, "m", "the robot's end-effector frame (its ee_frame), world"),
    Field("ee_euler", 3, "rad", "orientation of the end-effector frame, roll-pitch-yaw, world"),
    Field("ee_linear_velocity", 3, "m/s", "of the end-effector frame, world"),
    Field("ee_angular_velocity", 3, "rad/s", "of the end-effector frame, world"),
    Field("object_position", 3, "m", "cube centre, world"),
    Field("object_euler", 3, "rad", "cube orientation, roll-pitch-yaw, world"),
    Field("object_relative_position", 3, "m", "object_position - ee_position, world"),
    Field("object_linear_velocity", 3, "m/s", "of the cube, world"),
    Field("object_angular_velocity", 3, "rad/s", "of the cube, world"),
)
_HAND = Field("hand_opening", 1, "m", "the gripper's joint (the robot's gripper.joints[0])")
GOAL = Field("goal_position", 3, "m", "target of the cube centre, world")
#: The command layer's own state (option ``command_state``): what the guard last wrote against
#: what the joints measure. Known on any robot (it is this software's state), and it makes the
#: next hand motion predictable from the observation (``anthro-stack bench markov-gap``).
COMMAND_STATE = (
    Field("command_position_error", 8, "rad, m", "last written command - measured, 8 joints"),
    Field("command_velocity_error", 8, "rad/s, m/s", "written velocity - measured, 8 joints"),
    Field("command_acceleration", 8, "rad/s^2, m/s^2", "written acceleration, 8 joints"),
)


def observation_fields(task: str, command_state: bool = False) -> tuple[Field, ...]:
    """The fields of ``observation`` for a task (``push`` or ``pick_and_place``), with the
    command layer's state appended if ``command_state``."""
    extra = COMMAND_STATE if command_state else ()
    if task == "push":
        return (*_COMMON, *extra)
    if task == "pick_and_place":
        return (*_COMMON, _HAND, *extra)
    raise ValueError(f"unknown task {task!r}; valid: push, pick_and_place")


def slices(fields: tuple[Field, ...]) -> dict[str, slice]:
    out, i = {}, 0
    for f in fields:
        out[f.name] = slice(i, i + f.size)
        i += f.size
    return out


def observation_size(task: str, command_state: bool = False) -> int:
    return sum(f.size for f in observation_fields(task, command_state))


def layout_dict(task: str, command_state: bool = False) -> dict[str, object]:
    """A JSON-ready description of the policy input (for export metadata and docs)."""
    fields = observation_fields(task, command_state)
    sl = slices(fields)
    n = observation_size(task, command_state)
    return {
        "version": LAYOUT_VERSION,
        "task": task,
        "command_state": command_state,
        "frame": "world = arm base: origin at pedestal foot on the table top, x forward, z up",
        "observation": [
            {
                "name": f.name,
                "start": sl[f.name].start,
                "stop": sl[f.name].stop,
                "unit": f.unit,
                "description": f.description,
            }
            for f in fields
        ],
        "desired_goal": {
            "name": GOAL.name,
            "start": n,
            "stop": n + 3,
            "unit": GOAL.unit,
            "description": GOAL.description,
        },
        "policy_input": "concatenate(observation, desired_goal)",
        "policy_input_size": n + 3,
        "action": {
            "names": ["dx", "dy", "dz", "dgrip"],
            "range": [-1.0, 1.0],
            "scale": "times the action-clip limit [m per policy step]",
            "meaning": "hand target = measured ee position + scaled (dx, dy, dz); "
            "hand opening target = measured opening + scaled dgrip",
        },
    }
