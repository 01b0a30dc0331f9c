"""MIT frames: round trips within the stated quantization bound, clamping, DBC agreement."""

from __future__ import annotations

import cantools
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anthro_stack.config import ConfigError
from anthro_stack.paths import data_dir
from anthro_stack.targets.can import protocol as mit
from anthro_stack.targets.can.config import CanConfig, load_can_config

R = mit.MotorRanges(p_max=12.5, v_max=30.0, kp_max=500.0, kd_max=5.0, t_max=10.0)
DB = cantools.database.load_file(str(data_dir("hil") / "mit_motor.dbc"))


def half_step(lo: float, hi: float, bits: int) -> float:
    return mit.quantization_step(lo, hi, bits) / 2 + 1e-12


@settings(max_examples=300, deadline=None)
@given(
    p=st.floats(-12.5, 12.5),
    v=st.floats(-30, 30),
    kp=st.floats(0, 500),
    kd=st.floats(0, 5),
    t=st.floats(-10, 10),
)
def test_command_round_trip_within_half_a_step(p, v, kp, kd, t):
    data, clamped = mit.encode_command(mit.Command(p, v, kp, kd, t), R)
    assert len(data) == 8 and clamped == ()
    c = mit.decode_command(data, R)
    assert abs(c.p - p) <= half_step(-12.5, 12.5, 16)
    assert abs(c.v - v) <= half_step(-30, 30, 12)
    assert abs(c.kp - kp) <= half_step(0, 500, 12)
    assert abs(c.kd - kd) <= half_step(0, 5, 12)
    assert abs(c.t - t) <= half_step(-10, 10, 12)


@settings(max_examples=200, deadline=None)
@given(
    p=st.floats(-12.5, 12.5),
    v=st.floats(-30, 30),
    t=st.floats(-10, 10),
    motor_id=st.integers(0, 15),
    err=st.integers(0, 15),
    temp=st.integers(0, 255),
)
def test_reply_round_trip_and_dbc_agree(p, v, t, motor_id, err, temp):
    data, _ = mit.encode_reply(mit.Reply(motor_id, p, v, t, err, temp, temp), R)
    r = mit.decode_reply(data, R)
    assert (r.motor_id, r.error, r.t_mos) == (motor_id, err, temp)
    assert abs(r.p - p) <= half_step(-12.5, 12.5, 16)
    assert abs(r.v - v) <= half_step(-30, 30, 12)
    assert abs(r.t - t) <= half_step(-10, 10, 12)
    d = DB.get_message_by_name("MIT_REPLY").decode(data)
    assert d["p_int"] == mit.float_to_uint(p, -12.5, 12.5, 16)[0]
    assert (d["motor_id"], d["error"], d["t_rotor"]) == (motor_id, err, temp)


@settings(max_examples=200, deadline=None)
@given(
    p=st.floats(-12.5, 12.5),
    v=st.floats(-30, 30),
    kp=st.floats(0, 500),
    kd=st.floats(0, 5),
    t=st.floats(-10, 10),
)
def test_command_encoder_matches_the_dbc(p, v, kp, kd, t):
    data, _ = mit.encode_command(mit.Command(p, v, kp, kd, t), R)
    d = DB.get_message_by_name("MIT_COMMAND").decode(data)
    assert d["p_int"] == mit.float_to_uint(p, -12.5, 12.5, 16)[0]
    assert d["v_int"] == mit.float_to_uint(v, -30, 30, 12)[0]
    assert d["kp_int"] == mit.float_to_uint(kp, 0, 500, 12)[0]
    assert d["kd_int"] == mit.float_to_uint(kd, 0, 5, 12)[0]
    assert d["t_int"] == mit.float_to_uint(t, -10, 10, 12)[0]


@pytest.mark.parametrize("bad", [1e9, -1e9, float("inf"), float("nan"), 12.6])
def test_out_of_range_is_clamped_and_reported_never_wrapped(bad):
    data, clamped = mit.encode_command(mit.Command(bad, 0, 0, 0, 0), R)
    assert "p" in clamped
    c = mit.decode_command(data, R)
    assert -12.5 <= c.p <= 12.5
    if bad == bad:  # not NaN: clamped to the nearest end
        assert c.p == (12.5 if bad > 0 else -12.5)


def test_special_frames():
    assert mit.ENABLE.hex() == "fffffffffffffffc"
    assert mit.DISABLE.hex() == "fffffffffffffffd"
    assert mit.SET_ZERO.hex() == "fffffffffffffffe"


def test_bus_budget():
    assert mit.frame_bits() == 135  # 8-byte classic frame, worst-case stuffing, with IFS
    assert mit.bus_load(8, 240, 1e6) == pytest.approx(8 * 2 * 240 * 135 / 1e6)
    # the highest rate for 8 motors with command + reply at 80 % of 1 Mbit/s
    assert 0.8 / mit.bus_load(8, 1.0, 1e6) == pytest.approx(370.4, abs=0.1)


def test_config_refuses_an_overloaded_bus():
    import dataclasses

    cfg = load_can_config()
    fast = dataclasses.replace(cfg.bus, control_rate=500.0)
    with pytest.raises(ConfigError, match=r"at most 370 Hz"):
        CanConfig(robot=cfg.robot, bus=fast, motors=cfg.motors)
    with pytest.raises(ConfigError, match="motors must be"):
        CanConfig(robot=cfg.robot, bus=cfg.bus, motors=dict(list(cfg.motors.items())[:7]))
