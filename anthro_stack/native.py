"""Shared libraries built from the package's C and C++ sources, once per machine.

Two pieces of the hot path are compiled code that numba calls directly: the PyBullet C-API
plugin (``sim/capi_plugin.c``) and Ruckig's trajectory calculation (``control/_ruckig``). Their
sources ship with the package; :func:`build` compiles them with the system's compiler into the
user's cache (``$XDG_CACHE_HOME/anthro_stack``, else ``~/.cache/anthro_stack``), named by a hash
of the sources, the flags and what the caller adds (e.g. the version of the library it has to
match), so an edit or an upgrade builds anew and an unchanged one loads at once. Where there is
no compiler, or it fails, callers get None and the reason, and keep their Python path.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sysconfig
import tempfile
from collections.abc import Sequence
from pathlib import Path

#: seconds one compiler call may take before the build gives up
COMPILE_TIMEOUT = 300.0


def cache_dir() -> Path:
    """Where built libraries live."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "anthro_stack"


def compiler(language: str) -> str:
    """The compiler for ``language`` ("c": ``$CC``, else Python's; "c++": ``$CXX``, else
    ``c++``)."""
    if language == "c":
        return os.environ.get("CC") or (sysconfig.get_config_var("CC") or "cc").split()[0]
    if language == "c++":
        return os.environ.get("CXX") or (sysconfig.get_config_var("CXX") or "c++").split()[0]
    raise ValueError(f"language={language!r}; valid: c, c++")


def build(
    name: str,
    sources: Sequence[Path],
    language: str,
    flags: Sequence[str],
    include: Path | None = None,
    key: bytes = b"",
) -> tuple[Path | None, str]:
    """The shared library ``name`` built from ``sources`` with the headers under ``include``
    (built now if the cache has none for these sources, headers, flags and ``key``), and, if
    None, why. Sources compile side by side, one process per core; the library lands in the
    cache atomically (another process sees the whole file or none)."""
    digest = hashlib.sha256(key)
    for flag in flags:
        digest.update(flag.encode() + b"\0")
    headers = sorted(f for f in include.rglob("*") if f.is_file()) if include else []
    for source in [*sources, *headers]:
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    if include is not None:
        flags = [*flags, f"-I{include}"]
    out = cache_dir() / f"{name}-{digest.hexdigest()[:16]}.so"
    if out.is_file():
        return out, ""
    cc = compiler(language)
    if shutil.which(cc) is None:
        variable = "CC" if language == "c" else "CXX"
        return None, f"no {language} compiler ({cc!r} not found; set {variable})"
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=out.parent) as tmp:
            objects = [Path(tmp) / f"{k}-{s.stem}.o" for k, s in enumerate(sources)]
            jobs = [
                [cc, *flags, "-fPIC", "-c", str(s), "-o", str(o)]
                for s, o in zip(sources, objects, strict=True)
            ]
            built = Path(tmp) / out.name
            link = [cc, "-shared", "-o", str(built), *map(str, objects)]
            why = _run_all(jobs, os.cpu_count() or 1) or _run_all([link], 1)
            if why:
                return None, why
            os.replace(built, out)
    except OSError as exc:
        return None, f"cannot build {name} into {out.parent}: {exc}"
    return out, ""


def _run_all(commands: list[list[str]], parallel: int) -> str:
    """Run ``commands``, up to ``parallel`` at a time; "" or the first failure's message."""
    pending = list(commands)
    running: list[tuple[list[str], subprocess.Popen[str]]] = []
    failure = ""
    while pending or running:
        while pending and len(running) < parallel and not failure:
            command = pending.pop(0)
            running.append((command, subprocess.Popen(command, stderr=subprocess.PIPE, text=True)))
        command, process = running.pop(0)
        try:
            _, err = process.communicate(timeout=COMPILE_TIMEOUT)
        except subprocess.TimeoutExpired:
            process.kill()
            process.communicate()
            err, process.returncode = f"timed out after {COMPILE_TIMEOUT:.0f} s", 1
        if process.returncode != 0 and not failure:
            source = next((c for c in command if c.endswith((".c", ".cpp"))), command[-1])
            failure = f"{command[0]} failed on {Path(source).name}: {err.strip()[:200]}"
        if failure:
            pending.clear()
    return failure
