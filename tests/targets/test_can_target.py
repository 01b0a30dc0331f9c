"""CanTarget against scripted motors on python-can's virtual bus, on a host clock the test sets."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from contextlib import contextmanager

import can
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anthro_stack.targets.can import protocol as mit
from anthro_stack.targets.can.config import load_can_config
from anthro_stack.targets.can.target import CanTarget
from anthro_stack.types import JointCommand

CAN = load_can_config()
TIMEOUT = CAN.bus.reply_timeout


class Clock:
    """Host time [s] that moves only when the test says so."""

    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


class Motors:
    """The other end of the bus: answers what the test tells it to, with the motors at rest."""

    def __init__(self, channel: str) -> None:
        self.bus = can.Bus(interface="virtual", channel=channel, ignore_config=True)

    def answer(
        self, skip: tuple[str, ...] = (), at: dict[str, float] | None = None, copies: int = 1
    ) -> None:
        """One reply (``copies`` identical ones) from every motor (but ``skip``), whatever was
        sent to them; the motors in ``at`` report that joint position, the others 0."""
        while self.bus.recv(timeout=0.0) is not None:
            pass  # the host's frames: this scripted motor does not read them
        for name, m in CAN.motors.items():
            if name in skip:
                continue
            p = (at or {}).get(name, 0.0) * m.transmission
            data, _ = mit.encode_reply(mit.Reply(m.can_id & 0xF, p, 0.0, 0.0), m.ranges)
            for _ in range(copies):
                msg = can.Message(arbitration_id=m.master_id, data=data, is_extended_id=False)
                self.bus.send(msg)


@contextmanager
def scripted_rig(channel: str) -> Iterator[tuple[CanTarget, Clock, Motors]]:
    """An enabled CanTarget on its own channel, its scripted motors and its clock."""
    cfg = dataclasses.replace(CAN, bus=dataclasses.replace(CAN.bus, channel=channel))
    clock, motors = Clock(), Motors(channel)
    target = CanTarget(cfg, clock=clock)
    motors.answer()  # the answers to the enable frames, waiting in the host's queue
    target.enable()
    try:
        yield target, clock, motors
    finally:
        target.close()
        motors.bus.shutdown()


@pytest.fixture
def rig(request):  # type: ignore[no-untyped-def]
    with scripted_rig(f"can_target_{request.node.name}") as r:
        yield r


HOLD = JointCommand(np.zeros(8), np.zeros(8), np.zeros(8), 0.0)


def test_a_host_that_paused_does_not_make_answering_motors_silent(rig):
    target, clock, motors = rig
    target.write(HOLD)
    motors.answer()
    target.read_state()
    clock.t += 3 * TIMEOUT  # the host's own overrun: it sent nothing meanwhile
    assert target.faults() == ()
    # its feedback did age: that is the guard's feedback timeout to judge
    assert clock.t - target.read_state().timestamp == pytest.approx(3 * TIMEOUT)


def test_a_command_left_unanswered_makes_that_motor_silent(rig):
    target, clock, motors = rig
    target.write(HOLD)
    clock.t += TIMEOUT / 2
    motors.answer(skip=("elbow_flexion",))
    target.write(HOLD)  # the next tick's command, the elbow still owes the first one
    assert target.faults() == ()
    clock.t += TIMEOUT  # now 1.5 timeouts since the elbow's unanswered command
    motors.answer(skip=("elbow_flexion",))
    target.read_state()
    faults = target.faults()
    assert len(faults) == 1 and faults[0].startswith("elbow_flexion silent for 0.030 s"), faults
    motors.answer()  # a late reply answers it: the state is current again
    target.read_state()
    assert target.faults() == ()


ELBOW = "elbow_flexion"


def _elbow_speed(target: CanTarget) -> float:
    """The elbow's fastest believable speed [rad/s] (bus.max_speed_factor x its URDF limit)."""
    return float(target.max_speed[list(CAN.motors).index(ELBOW)])


def _tick(
    target: CanTarget, clock: Clock, motors: Motors, elbow: float, copies: int = 1
) -> None:
    target.write(HOLD)
    motors.answer(at={ELBOW: elbow}, copies=copies)
    clock.t += target.dt
    target.read_state()


@given(st.lists(st.integers(0, 3), min_size=1, max_size=30))
@settings(max_examples=20, deadline=None)
def test_replies_that_repeat_old_data_hide_motion_without_faulting(repeats):
    """The elbow moves at its URDF limit (half the believable speed); after each fresh reply
    it repeats that reply 0-3 times (old data, as a motor late with its sample does): the
    fresh reply after the repeats reports all the motion they hid, which is true motion."""
    with scripted_rig("can_target_repeats") as (target, clock, motors):
        per_tick = _elbow_speed(target) / CAN.bus.max_speed_factor * target.dt
        q = 0.0
        for k in repeats:
            q += per_tick
            _tick(target, clock, motors, q)  # a fresh reply
            fresh = q
            for _ in range(k):  # the motor moves on; its replies say where it was
                q += per_tick
                _tick(target, clock, motors, fresh)
        assert target.faults() == ()


def test_a_jump_after_a_long_rest_is_judged_over_the_reply_timeout_not_the_rest(rig):
    target, clock, motors = rig
    for _ in range(240):  # a second at rest: every reply says the same
        _tick(target, clock, motors, 0.0)
    assert target.faults() == ()
    jump = 1.5 * _elbow_speed(target) * TIMEOUT  # no motor moves this far in a reply timeout
    _tick(target, clock, motors, jump)
    faults = target.faults()
    assert len(faults) == 1 and f"{ELBOW} position jumped" in faults[0], faults


def test_a_jump_between_two_fresh_replies_is_judged_over_one_period(rig):
    target, clock, motors = rig
    v = _elbow_speed(target)
    _tick(target, clock, motors, 0.5 * v * target.dt)
    _tick(target, clock, motors, 1.0 * v * target.dt)  # half the believable speed: true
    assert target.faults() == ()
    _tick(target, clock, motors, 4.0 * v * target.dt)  # three periods' worth in one
    assert f"{ELBOW} position jumped" in target.faults()[0]


def test_a_motor_that_answers_a_command_many_times_gains_no_time_for_its_jumps(rig):
    """Five identical frames per command (a babbling motor) count as one period: moving at
    three times the believable speed between them still faults."""
    target, clock, motors = rig
    per_tick = 3.0 * _elbow_speed(target) * target.dt
    for k in range(6):
        _tick(target, clock, motors, k * per_tick, copies=5)
    assert f"{ELBOW} position jumped" in target.faults()[0]
