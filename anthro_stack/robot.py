"""Robots as data: ``controllers/robots/<name>.toml`` and its URDF, checked against each other.

A robot file names the URDF, the arm's joints in chain order, the end-effector frame, the home
pose and the gripper (:class:`RobotSpec`); :func:`load_robot` reads it with the one TOML loader
and checks it against the URDF, with a one-line error naming the file, the key and the valid
names (a missing joint, joints out of chain order, a frame that is not in the URDF, a gripper
joint that is not prismatic or revolute, a home pose outside the URDF's limits). The arm this
stack ships for is ``anthro_arm`` (:data:`DEFAULT_ROBOT`). Besides the description a robot file
holds the command layer's tables for this robot (:data:`CONTROLLER_TABLES`: workspace, task
region, limits, clearance links, tracking reflex; read by :mod:`anthro_stack.config`) and its CAN
motor map (:data:`CAN_TABLES`; read by :mod:`anthro_stack.targets.can.config`).

Nothing here imports a simulator or a kinematics library; ``sim`` and ``control`` build their own
models from the URDF and check them against this description.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import math
import xml.etree.ElementTree as ET
from dataclasses import MISSING, dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from anthro_stack.fileio import write_bytes_atomic
from anthro_stack.paths import data_dir
from anthro_stack.tomlio import ConfigError, check_range, check_ranges, from_dict, load_toml, ranged

GRIPPER_KINDS = {"none": 0, "joint": 1, "mimic_pair": 2}
#: how the simulator drives the gripper's joint: an ordinary position motor, or the anthro
#: hand's lead screw (a nut that holds any load and squeezes with the drive's force)
GRIPPER_DRIVES = ("position", "lead_screw")
#: the robot file's tables that configure the command layer and the CAN target for this
#: robot; :mod:`anthro_stack.config` and :mod:`anthro_stack.targets.can.config` read and check
#: them (the rest of the file is :class:`RobotSpec`)
CONTROLLER_TABLES = ("workspace", "task_region", "limits", "guard", "clearance")
CAN_TABLES = ("motors",)
#: the robot the envs, the command layer and the CLI use unless told another
DEFAULT_ROBOT = "anthro_arm"


@dataclass(frozen=True)
class GripperSpec:
    """The gripper: ``kind`` ``"none"``, ``"joint"`` (one DOF) or ``"mimic_pair"`` (two
    fingers, the second following the first), its joints in the URDF, and how the simulator
    drives it (:data:`GRIPPER_DRIVES`). The action's 4th component moves the first joint:
    its URDF lower limit is closed, its upper limit open; a mimic follows it."""

    kind: str = "none"
    joints: tuple[str, ...] = ()
    drive: str = "position"

    def __post_init__(self) -> None:
        if self.drive not in GRIPPER_DRIVES:
            raise ConfigError(f"gripper.drive={self.drive!r}; valid: {', '.join(GRIPPER_DRIVES)}")
        if self.kind not in GRIPPER_KINDS:
            raise ConfigError(f"gripper.kind={self.kind!r}; valid: {', '.join(GRIPPER_KINDS)}")
        if len(self.joints) != GRIPPER_KINDS[self.kind]:
            raise ConfigError(
                f"gripper.joints has {len(self.joints)} joints; kind {self.kind!r} has "
                f"{GRIPPER_KINDS[self.kind]}"
            )


@dataclass(frozen=True)
class MountSpec:
    """A tool URDF fixed to an arm link (a gripper for an arm that ships without one): its
    ``urdf`` (as :attr:`RobotSpec.urdf`), the arm ``parent`` link, and the offset of the tool's
    root link in it, ``xyz`` [m] and ``rpy`` [rad]."""

    urdf: str
    parent: str
    xyz: tuple[float, ...]
    rpy: tuple[float, ...]

    def __post_init__(self) -> None:
        for key in ("xyz", "rpy"):
            values = getattr(self, key)
            if len(values) != 3 or not all(math.isfinite(v) for v in values):
                raise ConfigError(f"mount.{key} must be 3 finite numbers, got {list(values)}")


@dataclass(frozen=True)
class OrientationSpec:
    """The end-effector frame's working orientation in the base frame,
    ``R = Rz(yaw) Ry(pitch) basis``: ``basis`` (3 rows of a rotation matrix) is the frame with
    the tool pointing at the table, ``pitch`` [rad] tilts it about the base's y axis and
    ``yaw`` [rad] turns it about z. The IK holds it (weighted against the position,
    ``[ik] orientation_weight``)."""

    basis: tuple[tuple[float, ...], ...]
    pitch: float = 0.0
    yaw: float = 0.0

    def __post_init__(self) -> None:
        B = np.array(self.basis, dtype=float)
        if B.shape != (3, 3) or not np.all(np.isfinite(B)):
            raise ConfigError("orientation.basis must be 3 rows of 3 finite numbers")
        if not (np.allclose(B @ B.T, np.eye(3), atol=1e-9) and np.linalg.det(B) > 0):
            raise ConfigError("orientation.basis must be a rotation matrix (orthonormal, det +1)")
        for key in ("pitch", "yaw"):
            check_range(f"orientation.{key}", getattr(self, key), -math.pi, math.pi)

    def rotation(self) -> np.ndarray:
        """The 3x3 rotation matrix of the working orientation."""
        cp, sp = math.cos(self.pitch), math.sin(self.pitch)
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        return Rz @ Ry @ np.array(self.basis, dtype=float)


@dataclass(frozen=True)
class ExpertSpec:
    """The gripper's geometry as the scripted experts use it (:mod:`anthro_stack.envs.expert`),
    world frame, working orientation, relative to the end-effector frame [m].

    Attributes:
        push_block_offset: centre of the closed gripper's block (what pushes the cube).
        push_block_half: its half extents along x and y.
        grasp_offset: where the cube's centre sits with the gripper open, centred for a grasp.
        hand_z: end-effector height when pushing or grasping a cube resting on the table.
        open_enough: the gripper coordinate above which it is open wide enough to descend
            over the cube [m].
        grasp_lift: the end-effector's height above the cube's centre once it holds it [m]
            (where the experts look for a held cube).
    """

    push_block_offset: tuple[float, float, float]
    push_block_half: tuple[float, float]
    grasp_offset: tuple[float, float, float]
    hand_z: float = ranged(MISSING, 0.0, 0.3)
    open_enough: float = ranged(MISSING, 0.0, 0.5)
    grasp_lift: float = ranged(MISSING, -0.1, 0.1)

    def __post_init__(self) -> None:
        check_ranges(self, "expert")
        for key in ("push_block_offset", "push_block_half", "grasp_offset"):
            values = getattr(self, key)
            if not all(math.isfinite(v) and abs(v) <= 0.3 for v in values):
                raise ConfigError(f"expert.{key} must be finite, within 0.3 m, got {list(values)}")


@dataclass(frozen=True)
class RobotSpec:
    """One ``controllers/robots/<name>.toml`` (module docstring).

    Attributes:
        name: the file's stem. description: one line for ``anthro-stack model``.
        urdf: the URDF: a path under one of the repository's data folders
            (``models/...``) or ``package:path`` inside an installed package
            (``pybullet_data:franka_panda/panda.urdf``).
        arm_joints: the arm's joints, proximal to distal. ee_frame: the controlled frame (a
            link or joint of the URDF below the last arm joint).
        home: the start pose of the arm joints [rad, m]. gripper: :class:`GripperSpec`.
        orientation: the end-effector's working orientation (:class:`OrientationSpec`).
        expert: the gripper's geometry for the scripted experts (:class:`ExpertSpec`).
        mount: a tool URDF fixed to an arm link (:class:`MountSpec`), or None.
    """

    urdf: str
    arm_joints: tuple[str, ...]
    ee_frame: str
    home: tuple[float, ...]
    orientation: OrientationSpec
    expert: ExpertSpec
    gripper: GripperSpec = GripperSpec()
    mount: MountSpec | None = None
    description: str = ""
    name: str = ""

    @property
    def urdf_path(self) -> Path:
        """The robot's URDF: the arm's, or with a mount the arm and tool in one file
        (:func:`mounted_urdf`)."""
        arm = resolve_urdf(self.urdf)
        return arm if self.mount is None else mounted_urdf(arm, self.mount)

    @property
    def joints(self) -> tuple[str, ...]:
        """The arm's joints, then the gripper's."""
        return (*self.arm_joints, *self.gripper.joints)

    @property
    def commanded(self) -> tuple[str, ...]:
        """The joints the command layer commands: the arm's, then the gripper's first (a
        mimic follows it): every joint vector of the command layer, the guard and the
        targets is in this order."""
        return (*self.arm_joints, *self.gripper.joints[:1])


def resolve_urdf(ref: str) -> Path:
    """The file of a robot file's ``urdf`` (:class:`RobotSpec`)."""
    if ":" in ref:
        package, _, rel = ref.partition(":")
        spec = importlib.util.find_spec(package)
        if spec is None or not spec.submodule_search_locations:
            raise ConfigError(f"urdf={ref!r}: no installed package {package!r}")
        path = Path(next(iter(spec.submodule_search_locations))) / rel
    else:
        folder, _, rel = ref.partition("/")
        try:
            path = data_dir(folder) / rel
        except (ValueError, FileNotFoundError) as exc:
            raise ConfigError(f"urdf={ref!r}: {exc}") from None
    if not path.is_file():
        raise ConfigError(f"urdf={ref!r}: no file {path}")
    return path


#: where composed URDFs (an arm with a mounted tool) are written, one file per content
URDF_CACHE = Path.home() / ".cache" / "anthro_stack" / "urdf"


def mesh_path(name: str, urdf: Path) -> Path:
    """A URDF's mesh file name as a path: ``package://rel``, ``file://rel`` and relative names
    are taken from the URDF's folder (where the packages that ship robots keep them)."""
    rel = name.removeprefix("package://").removeprefix("file://")
    return Path(rel) if Path(rel).is_absolute() else (urdf.parent / rel).resolve()


def _absolute_meshes(root: ET.Element, urdf: Path) -> None:
    """The mesh file names of ``urdf``'s tree ``root`` made absolute paths (the composed file
    lives elsewhere)."""
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name:
            mesh.set("filename", str(mesh_path(name, urdf)))


@lru_cache(maxsize=16)
def mounted_urdf(arm: Path, mount: MountSpec) -> Path:
    """One URDF of ``arm`` with ``mount``'s tool fixed to its parent link: the tool's links and
    joints appended, its root link joined by a fixed joint ``<root>_mount``; written once per
    content into :data:`URDF_CACHE` (atomically) and reused."""
    arm_root = ET.parse(arm).getroot()
    tool_path = resolve_urdf(mount.urdf)
    tool_root = ET.parse(tool_path).getroot()
    _absolute_meshes(arm_root, arm)
    _absolute_meshes(tool_root, tool_path)
    arm_links = {el.get("name", "") for el in arm_root.findall("link")}
    if mount.parent not in arm_links:
        raise ConfigError(f"mount.parent={mount.parent!r} is not a link of {arm.name}")
    tool_links = [el.get("name", "") for el in tool_root.findall("link")]
    children = {el.find("child").get("link") for el in tool_root.findall("joint")}  # type: ignore[union-attr]
    roots = [name for name in tool_links if name not in children]
    names = arm_links | {el.get("name", "") for el in arm_root.findall("joint")}
    tool_names = {*tool_links} | {el.get("name", "") for el in tool_root.findall("joint")}
    clash = sorted(names & tool_names)
    if len(roots) != 1 or clash:
        raise ConfigError(
            f"mount.urdf={mount.urdf!r}: needs one root link and names the arm does not use "
            f"(roots {roots}, shared names {clash})"
        )
    for el in [
        *tool_root.findall("material"),
        *tool_root.findall("link"),
        *tool_root.findall("joint"),
    ]:
        arm_root.append(el)
    joint = ET.SubElement(arm_root, "joint", name=f"{roots[0]}_mount", type="fixed")
    ET.SubElement(joint, "parent", link=mount.parent)
    ET.SubElement(joint, "child", link=roots[0])
    ET.SubElement(
        joint, "origin", xyz=" ".join(map(repr, mount.xyz)), rpy=" ".join(map(repr, mount.rpy))
    )
    text = ET.tostring(arm_root, encoding="unicode")
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = URDF_CACHE / f"{arm.stem}+{tool_path.stem}-{digest}.urdf"
    if not path.is_file():
        write_bytes_atomic(path, text.encode())
    return path


def robot_names() -> list[str]:
    return sorted(p.stem for p in (data_dir("controllers") / "robots").glob("*.toml"))


def robot_file(name: str) -> Path:
    """``controllers/robots/<name>.toml`` (or ``name`` itself, a path ending in ``.toml``: a
    robot file being written); a one-line error listing the robots if none."""
    if name.endswith(".toml"):
        if not Path(name).is_file():
            raise ConfigError(f"no robot file {name}")
        return Path(name)
    path = data_dir("controllers") / "robots" / f"{name}.toml"
    if not path.is_file():
        raise ConfigError(f"no robot {name!r}; valid: {', '.join(robot_names())}")
    return path


@lru_cache(maxsize=16)
def load_robot(name: str = DEFAULT_ROBOT) -> RobotSpec:
    """``controllers/robots/<name>.toml``, checked against its URDF (module docstring)."""
    return load_robot_file(robot_file(name))


def robot_tables(path: Path, names: tuple[str, ...]) -> dict[str, Any]:
    """The tables ``names`` of a robot file (those present), for the loaders that own them."""
    data = load_toml(path)
    return {k: data[k] for k in names if k in data}


def load_robot_file(path: Path) -> RobotSpec:
    """A robot file anywhere (named by its stem), checked against its URDF; every error is one
    line naming the file and the key. The controller's and the CAN target's tables
    (:data:`CONTROLLER_TABLES`, :data:`CAN_TABLES`) are theirs to check."""
    data = load_toml(path)
    own = {k: v for k, v in data.items() if k not in (*CONTROLLER_TABLES, *CAN_TABLES)}
    try:
        spec = from_dict(RobotSpec, {**own, "name": path.stem})
        check_robot(spec)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from exc
    return spec


@dataclass(frozen=True)
class _UrdfJoint:
    name: str
    type: str
    parent: str
    child: str


def _urdf_tree(path: Path) -> tuple[dict[str, _UrdfJoint], set[str]]:
    root = ET.parse(path).getroot()
    joints = {}
    for el in root.findall("joint"):
        parent, child = el.find("parent"), el.find("child")
        joints[el.get("name", "")] = _UrdfJoint(
            el.get("name", ""),
            el.get("type", ""),
            parent.get("link", "") if parent is not None else "",
            child.get("link", "") if child is not None else "",
        )
    return joints, {el.get("name", "") for el in root.findall("link")}


def _movable_above(link: str, by_child: dict[str, _UrdfJoint]) -> str | None:
    """The first movable joint above ``link`` (through fixed joints), or None at the root."""
    while link in by_child:
        joint = by_child[link]
        if joint.type != "fixed":
            return joint.name
        link = joint.parent
    return None


def check_robot(spec: RobotSpec) -> None:
    """``spec`` against its URDF; :class:`ConfigError` names the key and what is valid."""
    if not spec.arm_joints:
        raise ConfigError("arm_joints is empty; name the arm's joints, proximal to distal")
    joints, links = _urdf_tree(spec.urdf_path)
    movable = [j for j in joints.values() if j.type in ("revolute", "prismatic")]
    names = ", ".join(j.name for j in movable)
    by_child = {j.child: j for j in joints.values()}
    for i, name in enumerate(spec.arm_joints):
        if name not in joints or joints[name].type not in ("revolute", "prismatic"):
            raise ConfigError(
                f"arm_joints[{i}]={name!r} is not a revolute or prismatic joint (a continuous "
                f"one needs limits); valid: {names}"
            )
        above = _movable_above(joints[name].parent, by_child)
        want = spec.arm_joints[i - 1] if i else None
        if above != want:
            raise ConfigError(
                f"arm_joints[{i}]={name!r} follows {above!r} in the URDF, not {want!r}: the arm "
                "joints must be one serial chain, proximal to distal"
            )
    last = spec.arm_joints[-1]
    frames = links | set(joints)
    if spec.ee_frame not in frames:
        raise ConfigError(f"ee_frame={spec.ee_frame!r} is not a link or joint of {spec.urdf}")
    ee_link = joints[spec.ee_frame].child if spec.ee_frame in joints else spec.ee_frame
    if _movable_above(ee_link, by_child) != last:
        raise ConfigError(
            f"ee_frame={spec.ee_frame!r} is not carried by {last!r} (through fixed joints only: "
            "a frame on a finger moves with the gripper)"
        )
    for i, name in enumerate(spec.gripper.joints):
        if name not in joints or joints[name].type not in ("prismatic", "revolute"):
            raise ConfigError(
                f"gripper.joints[{i}]={name!r} is not a prismatic or revolute joint; valid: {names}"
            )
    if spec.gripper.kind == "mimic_pair":
        mimic = next(
            (el.find("mimic") for el in ET.parse(spec.urdf_path).getroot().findall("joint")
             if el.get("name") == spec.gripper.joints[1]),
            None,
        )  # fmt: skip
        if mimic is not None and (
            float(mimic.get("multiplier", "1")) != 1.0 or float(mimic.get("offset", "0")) != 0.0
        ):
            raise ConfigError(
                f"gripper.joints[1]={spec.gripper.joints[1]!r} mimics with a multiplier or offset; "
                "valid: multiplier 1, offset 0 (the pair moves as one coordinate)"
            )
        lead, follow = (parse_urdf(spec.urdf_path).joint(n) for n in spec.gripper.joints)
        if (lead.lower, lead.upper) != (follow.lower, follow.upper):
            raise ConfigError(
                f"gripper.joints: {follow.name}'s range [{follow.lower}, {follow.upper}] differs "
                f"from {lead.name}'s [{lead.lower}, {lead.upper}]; a mimic pair moves as one"
            )
    if len(spec.home) != len(spec.arm_joints):
        raise ConfigError(f"home has {len(spec.home)} values for {len(spec.arm_joints)} joints")
    model = parse_urdf(spec.urdf_path)
    for i, (name, q) in enumerate(zip(spec.arm_joints, spec.home, strict=True)):
        j = model.joint(name)
        if not j.lower <= q <= j.upper:
            raise ConfigError(
                f"home[{i}]={q} is outside {name}'s URDF range; valid: [{j.lower}, {j.upper}]"
            )


@dataclass(frozen=True)
class Joint:
    """One movable joint of the URDF. Units: rad and rad/s (revolute) or m and m/s (prismatic)."""

    name: str
    type: str
    axis: tuple[float, float, float]
    lower: float
    upper: float
    velocity: float
    effort: float


@dataclass(frozen=True)
class ArmModel:
    """Movable joints of the URDF, in chain order, plus the path they came from."""

    path: Path
    joints: tuple[Joint, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"no joint {name!r}; valid: {', '.join(self.names)}")

    def lower(self, names: tuple[str, ...]) -> np.ndarray:
        """Per joint of ``names``."""
        return np.array([self.joint(n).lower for n in names])

    def upper(self, names: tuple[str, ...]) -> np.ndarray:
        """Per joint of ``names``."""
        return np.array([self.joint(n).upper for n in names])

    def max_velocity(self, names: tuple[str, ...]) -> np.ndarray:
        """Per joint of ``names``."""
        return np.array([self.joint(n).velocity for n in names])


def _floats(text: str | None, n: int, what: str) -> tuple[float, ...]:
    values = tuple(float(v) for v in (text or "").split())
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{what}: expected {n} finite numbers, got {text!r}")
    return values


def parse_urdf(path: Path) -> ArmModel:
    """Read the movable joints of a URDF (revolute, prismatic) in file order."""
    root = ET.parse(path).getroot()
    joints = []
    for el in root.findall("joint"):
        jtype = el.get("type", "")
        if jtype not in ("revolute", "prismatic"):
            continue
        name = el.get("name", "")
        limit = el.find("limit")
        axis_el = el.find("axis")
        if limit is None:
            raise ValueError(f"{path}: joint {name!r} has no <limit>")
        axis = _floats(axis_el.get("xyz") if axis_el is not None else "1 0 0", 3, f"{name} axis")
        joints.append(
            Joint(
                name=name,
                type=jtype,
                axis=(axis[0], axis[1], axis[2]),
                lower=float(limit.get("lower", "nan")),
                upper=float(limit.get("upper", "nan")),
                velocity=float(limit.get("velocity", "nan")),
                effort=float(limit.get("effort", "nan")),
            )
        )
    return ArmModel(path=path, joints=tuple(joints))


@lru_cache(maxsize=16)
def joint_table(spec: RobotSpec) -> ArmModel:
    """The movable joints of ``spec``'s URDF (cached; it is immutable)."""
    return parse_urdf(spec.urdf_path)


def format_joint_table(model: ArmModel) -> str:
    """The joint table as fixed-width text (what ``anthro-stack model`` prints)."""
    header = (
        f"{'joint':<20}{'type':<11}{'axis':<14}{'lower':>9}{'upper':>9}"
        f"{'velocity':>10}{'effort':>8}"
    )
    lines = [f"model: {model.path}", header, "-" * len(header)]
    for j in model.joints:
        axis = " ".join(f"{a:+.0f}" for a in j.axis)
        lines.append(
            f"{j.name:<20}{j.type:<11}{axis:<14}{j.lower:>9.3f}{j.upper:>9.3f}"
            f"{j.velocity:>10.2f}{j.effort:>8.1f}"
        )
    lines.append("units: lower/upper in rad (revolute) or m (prismatic); velocity in rad/s or m/s;")
    lines.append("       effort in N*m or N")
    return "\n".join(lines)


def commanded_index(spec: RobotSpec, names: tuple[str, ...]) -> np.ndarray:
    """For each joint of ``names`` (a kinematics library's order of the URDF's joints) its
    index in the commanded vector (:attr:`RobotSpec.commanded`): a commanded joint its own, a
    mimic finger its leader's. A joint that is neither is refused."""
    commanded, follower = spec.commanded, spec.gripper.joints[1:]
    stray = [n for n in names if n not in commanded and n not in follower]
    if stray or any(n not in names for n in spec.joints):
        raise ValueError(f"{spec.name}: URDF joints {list(names)}, the robot file's {spec.joints}")
    return np.array([commanded.index(n) if n in commanded else len(commanded) - 1 for n in names])


def robot_identity(spec: RobotSpec) -> dict[str, str]:
    """What a policy records of the robot it was trained for: the robot's name and a SHA-256 of
    its joint table (each joint's name, type, axis, limits, velocity and effort, in chain
    order, and the end-effector frame), so a policy is refused on another robot or on the same
    name with other joints."""
    model = parse_urdf(spec.urdf_path)
    rows = [
        [j.name, j.type, list(j.axis), j.lower, j.upper, j.velocity, j.effort]
        for j in (model.joint(n) for n in spec.joints)
    ]
    text = json.dumps({"joints": rows, "ee_frame": spec.ee_frame}, sort_keys=True)
    return {"name": spec.name, "joints_sha256": hashlib.sha256(text.encode()).hexdigest()}
