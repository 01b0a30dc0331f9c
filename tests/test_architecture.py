"""Dependency directions (ARCHITECTURE.md / STYLE.md), checked on the source's imports."""

from __future__ import annotations

import ast
from pathlib import Path

import anthro_stack

ROOT = Path(anthro_stack.__file__).parent


def imported_modules(path: Path) -> set[str]:
    """The modules ``path`` imports, module-level or inside functions (``from pkg import mod``
    counts as importing ``pkg.mod``)."""
    edges: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            edges |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            edges.add(node.module)
            edges |= {f"{node.module}.{a.name}" for a in node.names}
    return edges


def modules(sub: str) -> list[Path]:
    return sorted((ROOT / sub).rglob("*.py")) if (ROOT / sub).is_dir() else [ROOT / f"{sub}.py"]


def test_rl_never_imports_envs_control_or_targets():
    for path in modules("rl"):
        bad = {
            m
            for m in imported_modules(path)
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


#: the command-line interface's modules: nothing but one another imports them
CLI_MODULES = ("anthro_stack.cli", "anthro_stack.cli_commands")


def test_nothing_imports_the_cli():
    cli_files = {ROOT.parent / (m.replace(".", "/") + ".py") for m in CLI_MODULES}
    assert all(path.is_file() for path in cli_files), cli_files
    for path in ROOT.rglob("*.py"):
        if path not in cli_files:
            assert not set(CLI_MODULES) & imported_modules(path), path


def test_pybullet_is_imported_only_in_sim():
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        if "pybullet" in {m.split(".")[0] for m in imported_modules(path)}:
            assert rel.startswith("sim/"), rel


def test_pinocchio_placo_ruckig_only_in_control():
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        mods = {m.split(".")[0] for m in imported_modules(path)}
        if mods & {"placo", "ruckig"}:
            assert rel.startswith("control/"), rel
        if "pinocchio" in mods:
            assert rel.startswith("control/"), rel


def test_sim_control_targets_import_only_small_shared_modules():
    shared = (
        "anthro_stack.types",
        "anthro_stack.config",
        "anthro_stack.paths",
        "anthro_stack.robot",
        "anthro_stack.sim",
        "anthro_stack.targets",
        "anthro_stack.control",
    )
    for sub in ("sim", "control", "targets"):
        for path in modules(sub):
            own = {m for m in imported_modules(path) if m.startswith("anthro_stack")}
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


def import_graph() -> dict[str, set[str]]:
    """Each module of the package -> the package's modules it imports, module-level or inside
    functions (``from pkg import mod`` counts as importing ``pkg.mod``)."""
    names = {}
    for path in ROOT.rglob("*.py"):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        names[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return {
        name: {e for e in imported_modules(path) if e in names and e != name}
        for name, path in names.items()
    }


def test_no_import_cycles():
    """No module reaches itself through imports (module-level or inside functions)."""
    graph = import_graph()
    cycles = []
    for start in graph:
        path, todo, seen = [start], [iter(sorted(graph[start]))], {start}
        while todo:  # depth-first from ``start``: a path back to it is a cycle
            nxt = next(todo[-1], None)
            if nxt is None:
                todo.pop()
                path.pop()
            elif nxt == start:
                cycles.append(" -> ".join([*path, start]))
                break
            elif nxt not in seen:
                seen.add(nxt)
                path.append(nxt)
                todo.append(iter(sorted(graph[nxt])))
    assert not cycles, cycles


def test_the_view_reads_and_only_entry_points_use_it():
    """``view/`` never imports a target, the guard, the command layer or the envs (it reads what
    a run hands it), only the entry points import it, and only its server imports viser."""
    entry = ("cli_commands.py", "deploy.py", "robustness.py", "bench/")
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        mods = imported_modules(path)
        if rel.startswith("view/"):
            bad = {
                m for m in mods
                if m.startswith(("anthro_stack.targets", "anthro_stack.safety",
                                 "anthro_stack.command", "anthro_stack.envs"))
            }  # fmt: skip
            assert not bad, (rel, bad)
        elif any(m.startswith("anthro_stack.view") for m in mods):
            assert rel.startswith(entry), rel
        if "viser" in {m.split(".")[0] for m in mods}:
            assert rel == "view/server.py", rel
