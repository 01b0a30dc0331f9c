"""Dependency directions (ARCHITECTURE.md / STYLE.md), checked on the source's imports."""

from __future__ import annotations

import ast
from pathlib import Path

import anthro_stack

ROOT = Path(anthro_stack.__file__).parent


def imports_of(path: Path) -> set[str]:
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
    return out


def modules(sub: str) -> list[Path]:
    return sorted((ROOT / sub).rglob("*.py")) if (ROOT / sub).is_dir() else [ROOT / f"{sub}.py"]


def test_rl_never_imports_envs_control_or_targets():
    for path in modules("rl"):
        bad = {
            m
            for m in imports_of(path)
            if m.startswith(
                (
                    "anthro_stack.envs",
                    "anthro_stack.control",
                    "anthro_stack.targets",
                    "anthro_stack.sim",
                    "pybullet",
                )
            )
        }
        assert not bad, (path, bad)


def test_nothing_imports_the_cli():
    for path in ROOT.rglob("*.py"):
        if path.name != "cli.py":
            assert "anthro_stack.cli" not in imports_of(path), path


def test_pybullet_is_imported_only_in_sim():
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        if "pybullet" in {m.split(".")[0] for m in imports_of(path)}:
            assert rel.startswith("sim/"), rel


def test_pinocchio_placo_ruckig_only_in_control():
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        mods = {m.split(".")[0] for m in imports_of(path)}
        if mods & {"placo", "ruckig"}:
            assert rel.startswith("control/"), rel
        if "pinocchio" in mods:
            assert rel.startswith("control/"), rel


def test_sim_control_targets_import_only_small_shared_modules():
    shared = (
        "anthro_stack.types",
        "anthro_stack.native",
        "anthro_stack.bundle",
        "anthro_stack.config",
        "anthro_stack.paths",
        "anthro_stack.robot",
        "anthro_stack.sim",
        "anthro_stack.targets",
        "anthro_stack.control",
    )
    for sub in ("sim", "control", "targets"):
        for path in modules(sub):
            own = {m for m in imports_of(path) if m.startswith("anthro_stack")}
            assert all(m.startswith(shared) for m in own), (path, own)


def test_only_the_guard_writes_to_targets():
    """No module but safety/guard.py calls ``.write(`` on a target or sets motor targets."""
    root = ROOT
    offenders = []
    for path in root.rglob("*.py"):
        rel = path.relative_to(root).as_posix()
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                name = node.func.attr
                if (
                    name == "write"
                    and rel != "safety/guard.py"
                    and "target" in ast.unparse(node.func.value)
                ):
                    offenders.append(f"{rel}:{node.lineno}")
                if name in (
                    "set_position_targets",
                    "setJointMotorControlArray",
                    "setJointMotorControl2",
                    "drive_motors",
                ) and rel not in (
                    "targets/pybullet.py",
                    "sim/scene.py",
                    "hil/rig.py",
                    "bench/env_throughput.py",
                ):
                    # hil/rig.py is the motor side of the bus: its motor targets come from
                    # the CAN frames the guard wrote. bench/env_throughput.py's bare-PyBullet
                    # baseline drives a scene of its own the way panda-gym does (no Target,
                    # no command layer): it measures what the command layer costs.
                    offenders.append(f"{rel}:{node.lineno}")
    assert not offenders, offenders


#: The compiled twin of a target write, and who may call each piece: the guard's tick loop
#: (safety/limits.py's stream_kernel, called by the guard alone) calls the target's compiled
#: write; only the PyBullet target's write drives the scene's compiled motor targets, and the
#: MIT plant's tick and substeps (sim/motors.py: the target's write and the HIL rig's plant call
#: them) its torques and its hand.
COMPILED_WRITERS = {
    "stream_write": {"safety/limits.py"},
    "stream_kernel": {"safety/guard.py"},
    "stream_drive": {"targets/pybullet.py"},
    "stream_step": {"targets/pybullet.py", "sim/motors.py"},
    "stream_torques": {"sim/motors.py"},
    "stream_drive_hand": {"sim/motors.py"},
    "mit_substeps": {"sim/motors.py"},
    "mit_tick": {"targets/pybullet.py", "sim/motors.py"},
}


def test_only_the_guard_writes_through_the_compiled_stream():
    offenders = []
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call):
                f = node.func
                name = (
                    f.id
                    if isinstance(f, ast.Name)
                    else f.attr
                    if isinstance(f, ast.Attribute)
                    else ""
                )
                if name in COMPILED_WRITERS and rel not in COMPILED_WRITERS[name]:
                    offenders.append(f"{rel}:{node.lineno} {name}")
    assert not offenders, offenders
