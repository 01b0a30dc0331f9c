"""Shared fixtures. Kinematic models are built once per session (they are read-only)."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="session")
def kin():
    from anthro_stack.control.ik import ArmKinematics

    return ArmKinematics()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
