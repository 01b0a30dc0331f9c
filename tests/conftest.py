"""Shared fixtures. Kinematic models are built once per session (they are read-only)."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="session")
def kin():
    from tests.robots import kinematics

    return kinematics()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture
def compiled_specializations():
    """A function: each of the package's numba kernels by name, with how many type signatures
    it has compiled (or loaded) in this process (compare before and after a loop)."""
    import sys

    from numba.core.registry import CPUDispatcher

    def specializations() -> dict[str, int]:
        return {
            f"{module.__name__}.{name}": len(kernel.overloads)
            for module in list(sys.modules.values())
            if getattr(module, "__name__", "").startswith("anthro_stack")
            for name, kernel in vars(module).items()
            if isinstance(kernel, CPUDispatcher)
        }

    return specializations
