"""Golden traces: recorded episodes and hand-overs of the one action path, replayed.

A trace that no longer matches is a change of behaviour: of what the robot is seen to do
(observations, rewards, statuses) or of what its motors get (every written command). Accept
an intended change by recording anew (``python -m tests.golden.scenarios NAME``) and say why
in the commit.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.golden.scenarios import SCENARIOS, load


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_the_path_replays_its_golden_trace(name):
    want, got = load(name), SCENARIOS[name]()
    assert sorted(got) == sorted(want)
    for key, expected in want.items():
        assert got[key].shape == expected.shape, key
        if expected.dtype.kind == "f":
            np.testing.assert_allclose(got[key], expected, rtol=0, atol=1e-7, err_msg=key)
        else:
            np.testing.assert_array_equal(got[key], expected, err_msg=key)


def test_the_traces_cover_every_hand_over_to_the_guard():
    """The hand-over trace holds every status the guard hands out on the way (a test of the
    scenario: a trace that never reached them would replay without checking them)."""
    from anthro_stack.types import Status

    seen = {Status(s) for s in load("handovers")["status"]} | {
        Status(s) for s in load("planner_failures")["status"]
    }
    assert {Status.OK, Status.CLAMPED, Status.HOLD_STALE_COMMAND, Status.ESTOP,
            Status.PLANNER_STOP} <= seen  # fmt: skip
    for task in ("push", "pick_and_place"):
        assert load(f"{task}_nominal")["success"][-1]
