"""MIT Mini-Cheetah motor frames (also used by Damiao and CubeMars motors), pure functions.

Command frame, 8 bytes, big-endian bit fields (no bus I/O here):

====  =======================================================
bits  field
====  =======================================================
16    position  p  in [-P_MAX, P_MAX]       rad
12    velocity  v  in [-V_MAX, V_MAX]       rad/s
12    kp           in [KP_MIN, KP_MAX]      N*m/rad
12    kd           in [KD_MIN, KD_MAX]      N*m*s/rad
12    torque    t  in [-T_MAX, T_MAX]       N*m (feed-forward)
====  =======================================================

Reply frame (sent by the motor after every command): byte 0 = error code (high nibble, Damiao)
and motor id (low nibble); position 16 bit, velocity 12, torque 12; Damiao adds the MOS and
rotor temperatures (bytes 6 and 7, degrees C). Special frames: ``FF*7 FC`` enable, ``... FD``
disable, ``... FE`` set the current position as zero.

A value maps linearly onto the integer range: ``x_int = round((x - lo) / (hi - lo) * (2^bits
- 1))``. The quantization error of a round trip is at most half a step,
``(hi - lo) / (2 * (2^bits - 1))``. Values outside the range are clamped (never wrapped) and
the clamp is reported.
"""

from __future__ import annotations

from dataclasses import dataclass

from anthro_stack.config import check_ranges, ranged

ENABLE = bytes([0xFF] * 7 + [0xFC])
DISABLE = bytes([0xFF] * 7 + [0xFD])
SET_ZERO = bytes([0xFF] * 7 + [0xFE])
SPECIAL = {ENABLE: "enable", DISABLE: "disable", SET_ZERO: "set_zero"}
#: field widths of the position and velocity fields [bits] (commands and replies)
POSITION_BITS = 16
VELOCITY_BITS = 12


@dataclass(frozen=True)
class MotorRanges:
    """Encoding ranges of one motor model (firmware constants), SI units."""

    p_max: float = ranged(12.5, 0.0, 1e4, lo_open=True)  # [rad]
    v_max: float = ranged(30.0, 0.0, 1e4, lo_open=True)  # [rad/s]
    kp_max: float = ranged(500.0, 0.0, 1e5, lo_open=True)  # [N m/rad]
    kd_max: float = ranged(5.0, 0.0, 1e4, lo_open=True)  # [N m s/rad]
    t_max: float = ranged(10.0, 0.0, 1e4, lo_open=True)  # [N m]

    def __post_init__(self) -> None:
        check_ranges(self, "MotorRanges")


def quantization_step(lo: float, hi: float, bits: int) -> float:
    """Value of one integer step; the round-trip error bound is half of it."""
    return (hi - lo) / ((1 << bits) - 1)


def float_to_uint(x: float, lo: float, hi: float, bits: int) -> tuple[int, bool]:
    """(integer, clamped): x clamped into [lo, hi], then mapped onto 0 .. 2^bits - 1."""
    clamped = not (lo <= x <= hi)  # NaN counts as clamped too
    if x != x:
        x = 0.5 * (lo + hi)
    x = min(max(x, lo), hi)
    span = (1 << bits) - 1
    return round((x - lo) / (hi - lo) * span), clamped


def uint_to_float(u: int, lo: float, hi: float, bits: int) -> float:
    return lo + (hi - lo) * u / ((1 << bits) - 1)


@dataclass(frozen=True)
class Command:
    p: float
    v: float
    kp: float
    kd: float
    t: float


@dataclass(frozen=True)
class Reply:
    motor_id: int
    p: float
    v: float
    t: float
    error: int = 0
    t_mos: int = 0
    t_rotor: int = 0


def encode_command(cmd: Command, r: MotorRanges) -> tuple[bytes, tuple[str, ...]]:
    """8-byte MIT command and the names of fields that had to be clamped."""
    p, cp = float_to_uint(cmd.p, -r.p_max, r.p_max, POSITION_BITS)
    v, cv = float_to_uint(cmd.v, -r.v_max, r.v_max, VELOCITY_BITS)
    kp, ckp = float_to_uint(cmd.kp, 0.0, r.kp_max, 12)
    kd, ckd = float_to_uint(cmd.kd, 0.0, r.kd_max, 12)
    t, ct = float_to_uint(cmd.t, -r.t_max, r.t_max, 12)
    data = bytes(
        [
            p >> 8,
            p & 0xFF,
            v >> 4,
            ((v & 0xF) << 4) | (kp >> 8),
            kp & 0xFF,
            kd >> 4,
            ((kd & 0xF) << 4) | (t >> 8),
            t & 0xFF,
        ]
    )
    clamped = tuple(
        n for n, c in zip(("p", "v", "kp", "kd", "t"), (cp, cv, ckp, ckd, ct), strict=True) if c
    )
    return data, clamped


def decode_command(data: bytes, r: MotorRanges) -> Command:
    if len(data) != 8:
        raise ValueError(f"MIT command must be 8 bytes, got {len(data)}")
    p = (data[0] << 8) | data[1]
    v = (data[2] << 4) | (data[3] >> 4)
    kp = ((data[3] & 0xF) << 8) | data[4]
    kd = (data[5] << 4) | (data[6] >> 4)
    t = ((data[6] & 0xF) << 8) | data[7]
    return Command(
        uint_to_float(p, -r.p_max, r.p_max, POSITION_BITS),
        uint_to_float(v, -r.v_max, r.v_max, VELOCITY_BITS),
        uint_to_float(kp, 0.0, r.kp_max, 12),
        uint_to_float(kd, 0.0, r.kd_max, 12),
        uint_to_float(t, -r.t_max, r.t_max, 12),
    )


def encode_reply(rep: Reply, r: MotorRanges) -> tuple[bytes, tuple[str, ...]]:
    if not (0 <= rep.motor_id <= 15 and 0 <= rep.error <= 15):
        raise ValueError("motor_id and error must fit in 4 bits")
    p, cp = float_to_uint(rep.p, -r.p_max, r.p_max, POSITION_BITS)
    v, cv = float_to_uint(rep.v, -r.v_max, r.v_max, VELOCITY_BITS)
    t, ct = float_to_uint(rep.t, -r.t_max, r.t_max, 12)
    data = bytes(
        [
            (rep.error << 4) | rep.motor_id,
            p >> 8,
            p & 0xFF,
            v >> 4,
            ((v & 0xF) << 4) | (t >> 8),
            t & 0xFF,
            rep.t_mos & 0xFF,
            rep.t_rotor & 0xFF,
        ]
    )
    clamped = tuple(n for n, c in zip(("p", "v", "t"), (cp, cv, ct), strict=True) if c)
    return data, clamped


def decode_reply(data: bytes, r: MotorRanges) -> Reply:
    if len(data) != 8:
        raise ValueError(f"MIT reply must be 8 bytes, got {len(data)}")
    p = (data[1] << 8) | data[2]
    v = (data[3] << 4) | (data[4] >> 4)
    t = ((data[4] & 0xF) << 8) | data[5]
    return Reply(
        data[0] & 0xF,
        uint_to_float(p, -r.p_max, r.p_max, POSITION_BITS),
        uint_to_float(v, -r.v_max, r.v_max, VELOCITY_BITS),
        uint_to_float(t, -r.t_max, r.t_max, 12),
        error=data[0] >> 4,
        t_mos=data[6],
        t_rotor=data[7],
    )


def frame_bits(data_bytes: int = 8, extended: bool = False) -> int:
    """Worst-case bits on the wire of one classic CAN data frame, bit stuffing included.

    11-bit id: 44 + 8n framing bits of which 34 + 8n are stuffable -> (34 + 8n - 1) // 4 stuff
    bits at most, plus 3 interframe bits (the usual worst-case formula).
    """
    n = data_bytes
    if extended:
        base, stuffable = 64 + 8 * n, 54 + 8 * n
    else:
        base, stuffable = 44 + 8 * n, 34 + 8 * n
    return base + (stuffable - 1) // 4 + 3


def bus_load(motors: int, rate_hz: float, bitrate: float, frames_per_motor: int = 2) -> float:
    """Fraction of the bus used by command + reply frames of ``motors`` at ``rate_hz``."""
    return motors * frames_per_motor * rate_hz * frame_bits() / bitrate
