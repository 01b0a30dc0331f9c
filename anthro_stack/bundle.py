"""Many arguments of a compiled call as one.

numba's dispatcher types and unboxes every argument of every call from Python: about 0.05 µs
for an array, several µs for a tuple of tuples of arrays. The command layer's constants for an
action's target (its kinematics, bounds, IK and clearance models: 17 items, most of them
arrays or tuples of arrays) cost 6.7-7.6 µs a call that way
(``docs/results/diagnostics/dispatch_cost.py``). A :class:`Bundle` holds such a tuple in one
numba ``StructRef``: the call passes one object (~0.9 µs whatever it holds), and compiled code
reads the tuple as ``bundle.values``.

Build a bundle once for values that stay (they are held by reference: arrays in it are the
caller's arrays, so writes into them are seen by both sides). Compiled functions that take one
load from numba's cache like any other (``StructRef`` types pickle by reference).
"""

from __future__ import annotations

from typing import Any

from numba import njit
from numba.core import types
from numba.experimental import structref


@structref.register
class BundleType(types.StructRef):
    """numba's type of a :class:`Bundle`: the type of its ``values`` tuple."""

    def preprocess_fields(self, fields: Any) -> tuple[tuple[str, types.Type], ...]:
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Bundle(structref.StructRefProxy):
    """``Bundle(values)``: the tuple ``values`` for compiled code, as ``bundle.values``."""

    def __new__(cls, values: tuple[Any, ...]) -> Bundle:
        if not isinstance(values, tuple):
            raise TypeError(f"a Bundle holds a tuple, got {type(values).__name__}")
        # (built by a cached compiled call: StructRefProxy's own constructor compiles anew
        # in every process: with it a new process's first env reset took 3.5 s, not 1.1)
        return _new(values)

    @property
    def values(self) -> tuple[Any, ...]:
        """The tuple (read back through compiled code: for inspection, not for loops)."""
        return _values(self)


@njit
def _values(bundle: Bundle) -> tuple[Any, ...]:  # pragma: no cover - compiled
    return bundle.values


@njit(cache=True)
def _new(values: tuple[Any, ...]) -> Bundle:  # pragma: no cover - compiled
    return Bundle(values)


structref.define_proxy(Bundle, BundleType, ["values"])
