"""CanTarget against scripted motors on python-can's virtual bus, on a host clock the test sets."""

from __future__ import annotations

import dataclasses

import can
import numpy as np
import pytest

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

    def answer(self, skip: tuple[str, ...] = ()) -> None:
        """One reply from every motor (but ``skip``), whatever was sent to them."""
        while self.bus.recv(timeout=0.0) is not None:
            pass  # the host's frames: this scripted motor does not read them
        for name, m in CAN.motors.items():
            if name in skip:
                continue
            data, _ = mit.encode_reply(mit.Reply(m.can_id & 0xF, 0.0, 0.0, 0.0), m.ranges)
            self.bus.send(can.Message(arbitration_id=m.master_id, data=data, is_extended_id=False))


@pytest.fixture
def rig(request):  # type: ignore[no-untyped-def]
    channel = f"can_target_{request.node.name}"
    cfg = dataclasses.replace(CAN, bus=dataclasses.replace(CAN.bus, channel=channel))
    clock, motors = Clock(), Motors(channel)
    target = CanTarget(cfg, clock=clock)
    motors.answer()  # the answers to the enable frames, waiting in the host's queue
    target.enable()
    yield target, clock, motors
    target.close()
    motors.bus.shutdown()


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
