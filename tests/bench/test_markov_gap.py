"""The Markov gap of the observation under the command layer, measured (slow)."""

from __future__ import annotations

import numpy as np
import pytest

from anthro_stack.bench.markov_gap import measure


@pytest.mark.slow
def test_command_state_makes_the_next_hand_motion_more_predictable():
    r = measure(episodes=24, steps=1500)
    assert r.samples == 24 * 150
    # the direction is the claim (the bench's figures: docs/benchmarks.md)
    assert np.mean(r.rms_with_mm) < np.mean(r.rms_without_mm), r
