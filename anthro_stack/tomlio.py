"""The one TOML loader: frozen dataclasses from TOML tables, unknown keys and out-of-range
values refused with a one-line :class:`ConfigError` naming the key and the valid range.

Every configuration file of the package (controllers, robots, training presets, CAN, HIL
scenarios) is read through :func:`load_toml` and :func:`from_dict`; a field declares its range
with :func:`ranged`.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import types
import typing
from collections.abc import Sequence
from dataclasses import field
from pathlib import Path
from typing import Any, TypeVar

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration file or table that does not match its dataclass."""


def check_range(name: str, value: float, lo: float, hi: float, *, lo_open: bool = False) -> None:
    ok = (value > lo if lo_open else value >= lo) and value <= hi and math.isfinite(value)
    if not ok:
        bracket = "(" if lo_open else "["
        raise ConfigError(f"{name}={value!r} is out of range; valid: {bracket}{lo}, {hi}]")


def ranged(
    default: Any, lo: float, hi: float, *, lo_open: bool = False, n: int | None = None
) -> Any:
    """A dataclass field with its valid range declared on it: a number in [lo, hi] (or (lo,
    hi] with ``lo_open``), or with ``n`` a vector of ``n`` such numbers. :func:`check_ranges`
    checks every such field of an instance, with one message style. ``default``
    ``dataclasses.MISSING``: the file must give the value."""
    return field(default=default, metadata={"range": (lo, hi, lo_open, n)})


def check_ranges(obj: Any, section: str) -> None:
    """Check each :func:`ranged` field of dataclass instance ``obj``; errors name
    ``section.field`` and the valid range."""
    for f in dataclasses.fields(obj):
        spec = f.metadata.get("range")
        if spec is None:
            continue
        lo, hi, lo_open, n = spec
        name = f"{section}.{f.name}"
        if n is None:
            check_range(name, getattr(obj, f.name), lo, hi, lo_open=lo_open)
        else:
            _check_vector(name, getattr(obj, f.name), n, lo, hi, lo_open=lo_open)


def _check_vector(
    name: str, values: Sequence[float], n: int, lo: float, hi: float, *, lo_open: bool = False
) -> None:
    if len(values) != n:
        raise ConfigError(f"{name} must have {n} entries, got {len(values)}")
    for i, v in enumerate(values):
        check_range(f"{name}[{i}]", float(v), lo, hi, lo_open=lo_open)


def _convert(value: Any, hint: Any, where: str) -> Any:
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint) and isinstance(hint, type):
        if isinstance(value, hint):
            return value  # (built and checked already)
        if not isinstance(value, dict):
            raise ConfigError(f"{where} must be a table")
        return from_dict(hint, value, where)
    if origin is dict:
        _, vtype = typing.get_args(hint)
        if not isinstance(value, dict):
            raise ConfigError(f"{where} must be a table")
        return {k: _convert(v, vtype, f"{where}.{k}") for k, v in value.items()}
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{where} must be an array")
        args = typing.get_args(hint)
        elem = args[0]
        return tuple(_convert(v, elem, f"{where}[{i}]") for i, v in enumerate(value))
    if origin in (typing.Union, types.UnionType):
        return _union(value, typing.get_args(hint), where)
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{where} must be a number, got {value!r}")
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} must be an integer, got {value!r}")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be a string, got {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where} must be true or false, got {value!r}")
        return value
    return value


def _union(value: Any, members: tuple[Any, ...], where: str) -> Any:
    """A value of a union hint: a table becomes the member dataclass whose fields are exactly
    its keys; anything else passes as it is (its field's checks judge it)."""
    tables = [m for m in members if dataclasses.is_dataclass(m) and isinstance(m, type)]
    if not isinstance(value, dict) or not tables:
        return value
    for member in tables:
        if set(value) == {f.name for f in dataclasses.fields(member)}:
            return from_dict(member, value, where)
    shapes = " or ".join(
        "{" + ", ".join(f.name for f in dataclasses.fields(m)) + "}" for m in tables
    )
    raise ConfigError(f"{where} = {value!r}: a table here is {shapes}")


def from_dict(cls: type[T], table: dict[str, Any], where: str = "") -> T:
    """Build dataclass ``cls`` from a TOML table; unknown keys raise :class:`ConfigError`."""
    assert dataclasses.is_dataclass(cls)
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(table) - names)
    prefix = f"{where}." if where else ""
    if unknown:
        raise ConfigError(
            f"unknown key(s) {', '.join(prefix + k for k in unknown)}; "
            f"valid: {', '.join(sorted(names))}"
        )
    missing = sorted(
        f.name
        for f in dataclasses.fields(cls)
        if f.init
        and f.name not in table
        and f.default is dataclasses.MISSING
        and f.default_factory is dataclasses.MISSING
    )
    if missing:
        raise ConfigError(f"missing key(s) {', '.join(prefix + k for k in missing)}")
    kwargs = {k: _convert(v, hints[k], prefix + k) for k, v in table.items()}
    return cls(**kwargs)


def load_toml(path: Path) -> dict[str, Any]:
    """Parse a TOML file; a syntax error names the file."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: {exc}") from exc


def load_dataclass(cls: type[T], path: Path) -> T:
    """Read a TOML file into dataclass ``cls``; every error names the file."""
    data = load_toml(path)  # its errors already name the file
    try:
        return from_dict(cls, data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from exc
