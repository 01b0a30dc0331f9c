"""The adversarial contact audit (``anthro-stack bench contact-audit``) as tests: one stream in
the default suite, the whole audit's targets as a slow test (issue 12's measured targets)."""

from __future__ import annotations

import pytest

from anthro_stack.bench.contact_audit import (
    action_streams,
    audit_stream,
    clearance_model,
    run_audit,
)

#: the targets: measured speed / configured limit, position beyond the URDF limits [rad, m],
#: the lowest clearance point of the commanded stream [m] (the plan is checked at 25 ms samples)
MAX_SPEED_RATIO = 1.2
MAX_POSITION_EXCESS = 0.005
MIN_COMMANDED_CLEARANCE = -0.002


@pytest.mark.parametrize("stream", ["alternating-12", "salted-4", "nan-block-5", "salted-16"])
def test_an_adversarial_stream_keeps_the_arm_clear_and_inside_its_limits(stream):
    """Every command the motors get is watched (the target's write): under full-speed
    reversals, actions salted with NaN and +-inf, and a block of all-NaN actions."""
    i = int(stream.rsplit("-", 1)[1])
    name, actions = next(s for s in action_streams(20) if s[0] == stream)
    r = audit_stream(
        "push", name, actions[:60], seed=7_000_000 + i, clearance=clearance_model("anthro_arm")
    )
    assert r.exceptions == 0
    assert r.clearance_commanded >= MIN_COMMANDED_CLEARANCE
    assert r.position_excess <= MAX_POSITION_EXCESS
    assert r.velocity_ratio_arm <= MAX_SPEED_RATIO


@pytest.fixture(scope="module")
def audit():
    return run_audit(progress=False)


@pytest.mark.slow
def test_audit_positions_clearance_and_exceptions(audit):
    for r in audit:
        assert r.exceptions == 0, r
        assert r.position_excess <= MAX_POSITION_EXCESS, r
        assert r.clearance_commanded >= MIN_COMMANDED_CLEARANCE, r


@pytest.mark.slow
def test_audit_every_joint_speed(audit):
    """Every measured joint speed of the 40 streams within 1.2x its configured limit. The last
    stream above it, pick-and-place reversal-15 (the thumb pad meeting the table at 1.37x),
    ended with the thumb's free-hand margin (``[clearance] free_hand_link_margins``); Push
    random-9 (palm and thumb landing on the cube, 1.39x) with the keep-out from the cube."""
    for r in audit:
        assert r.velocity_ratio <= MAX_SPEED_RATIO, r
