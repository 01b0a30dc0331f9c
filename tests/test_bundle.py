"""A Bundle hands a tuple to compiled code as one argument, by reference, and loads from
numba's cache in a new process."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from numba import njit

from anthro_stack.bundle import Bundle


@njit
def _first_plus(bundle):  # type: ignore[no-untyped-def]
    a, (b, x) = bundle.values
    a[0] += x + b[1]
    return a[0]


def test_compiled_code_reads_the_tuple_and_writes_through_to_the_callers_arrays():
    a, b = np.ones(3), np.array([0.0, 2.0])
    bundle = Bundle((a, (b, 1.5)))
    assert _first_plus(bundle) == 4.5
    assert a[0] == 4.5  # the bundle holds the caller's array, not a copy
    held = bundle.values
    assert np.shares_memory(held[0], a) and held[1][1] == 1.5


def test_only_a_tuple_is_bundled():
    with pytest.raises(TypeError, match="a Bundle holds a tuple, got list"):
        Bundle([np.ones(2)])  # type: ignore[arg-type]


_BUILD = (
    "import numpy as np; from anthro_stack.bundle import Bundle, _new; "
    "Bundle((np.zeros(2), (np.zeros((2, 2)), 1.0), 3)); "
    "print(sum(_new.stats.cache_misses.values()))"
)


def test_a_new_process_builds_a_known_bundle_type_from_numbas_cache():
    """StructRef's own constructor compiles in every process (with it a new process's first env
    reset took 3.5 s, not 1.1); the bundle's is a cached compiled call: the second process
    compiles nothing (the first may have)."""
    for _ in range(2):
        out = subprocess.run(
            [sys.executable, "-c", _BUILD], capture_output=True, text=True, check=True
        )
    assert out.stdout.split()[-1] == "0"
