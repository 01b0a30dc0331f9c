"""The adversarial contact audit (``anthro-stack bench contact-audit``) as tests: one stream in
the default suite, the whole audit's targets as a slow test (issue 12's measured targets)."""

from __future__ import annotations

import pytest

from anthro_stack.bench.contact_audit import action_streams, audit_stream, run_audit

#: the targets: measured speed / configured limit, position beyond the URDF limits [rad, m],
#: the lowest clearance point of the commanded stream [m] (the plan is checked at 25 ms samples)
MAX_SPEED_RATIO = 1.2
MAX_POSITION_EXCESS = 0.005
MIN_COMMANDED_CLEARANCE = -0.002


def test_one_adversarial_stream_keeps_the_arm_clear_and_inside_its_limits():
    name, actions = next(s for s in action_streams(20) if s[0] == "alternating-16")
    r = audit_stream("push", name, actions[:60], seed=7_000_016)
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


#: The measured state (docs/command_layer.md), with the shipped config: 1 of the 40 streams goes
#: above 1.2x - pick-and-place reversal-15 (the thumb pad at 1.37x as it meets the table,
#: commanded 0.2 mm above it and measured 0.5 mm lower). Push random-9 (the palm and the thumb
#: landing on the cube, 1.39x) ended with the keep-out from the cube: 0.95x. These tests keep it
#: from getting worse; the strict xfail below is the issue's target.
MAX_STREAMS_ABOVE = 1
MAX_IMPACT_RATIO = 1.4


@pytest.mark.slow
def test_audit_speeds_stay_at_the_measured_state(audit):
    above = [r for r in audit if r.velocity_ratio > MAX_SPEED_RATIO]
    assert len(above) <= MAX_STREAMS_ABOVE, above
    for r in audit:
        assert r.velocity_ratio <= MAX_IMPACT_RATIO, r


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="the thumb pad meeting the table (pick-and-place reversal-15, 1.37x), see "
    "docs/command_layer.md",
)
def test_audit_every_joint_speed(audit):
    for r in audit:
        assert r.velocity_ratio <= MAX_SPEED_RATIO, r
