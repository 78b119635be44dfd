"""The bridge's datagrams, version 2: little-endian binary, one message per UDP datagram.

Every datagram starts with a 12-byte header (magic ``b"FS"``, version, type, the sender's
session and sequence number) and the type fixes the rest, so the length alone exposes a
truncated or padded datagram before any value is read. `decode` judges one datagram on its own:
structure and finite values. What depends on the stream or the receiver (sender, session,
sequence, the floor, the robot's limits) is `gate.Gate`'s. docs/udp.md is the reference.

Sequence numbers are 32-bit serial numbers (RFC 1982): they wrap from 2**32 - 1 to 0, and
`newer` says which of two is the later. A session is the run of datagrams one sender numbers:
a sender picks a fresh random session id each time it starts, so a restarted peer is told
from a replay of the old one without any handshake.
"""

from __future__ import annotations

import math
import secrets
import struct
from typing import NamedTuple

import numpy as np

MAGIC = b"FS"
VERSION = 2
#: message types: robot -> controller (STATE, SCAN) and controller -> robot (WHEELS)
STATE, SCAN, WHEELS = 1, 2, 3
#: STATE flags: the watchdog holds the robot still; its body touches an obstacle
FLAG_WATCHDOG, FLAG_CONTACT = 1, 2
#: the largest UDP payload over IPv4
MAX_DATAGRAM = 65507
#: a scan range of 0 mm means the beam had no return
NO_RETURN_MM = 0

#: sequence numbers live in this many values (u32) and wrap
SERIAL = 2 ** 32
#: RFC 1982's window: a number is after another when less than half the space ahead of it
HALF = SERIAL // 2

HEADER = struct.Struct("<2sBBII")   # magic, version, type, session, seq
_STATE = struct.Struct("<6dIHH")    # t, x, y, theta, v_left, v_right, ack, flags, n_gas
_SCAN = struct.Struct("<d4fH")      # t, angle_min, angle_step, offset_x, offset_y, n_ranges
_WHEELS = struct.Struct("<2dI")     # v_left, v_right, reply_to
_STATE_FLOATS = ("t_s", "x_m", "y_m", "theta_rad", "v_left_mps", "v_right_mps")
_SCAN_FLOATS = ("t_s", "angle_min_rad", "angle_step_rad", "offset_x_m", "offset_y_m")
_GAS = np.dtype("<f4")
_RANGE = np.dtype("<u2")


class Dropped(Exception):
    """A datagram refused, with the one-word reason it is counted under and, for a value, a
    line naming the message, the field, the value and its bound."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(detail or reason)
        self.reason = reason
        self.detail = detail


def new_session() -> int:
    """A fresh session id: random, so a restarted sender never reuses its last one."""
    return secrets.randbits(32)


def next_seq(seq: int) -> int:
    """The sequence number after `seq`, wrapping from 2**32 - 1 to 0."""
    return (seq + 1) % SERIAL


def newer(seq: int, than: int) -> bool:
    """Whether `seq` comes after `than` in serial-number order (RFC 1982, 32 bits): less than
    half the number space ahead. 2**32 - 1 is followed by 0; a number 2**31 away is neither
    newer nor older, so it is not newer."""
    return 0 < (seq - than) % SERIAL < HALF


def in_serial_range(seq: int, first: int, last: int) -> bool:
    """Whether `seq` lies from `first` to `last` inclusive, counting on across the wrap."""
    return (seq - first) % SERIAL <= (last - first) % SERIAL


class State(NamedTuple):
    """The robot after a control step: pose, the wheel speeds it applied, the last command it
    accepted (`ack`, 0 before any), flags and the filtered gas readings (0-100)."""

    seq: int
    t_s: float
    x_m: float
    y_m: float
    theta_rad: float
    v_left_mps: float
    v_right_mps: float
    ack: int
    flags: int
    gas_pct: tuple[float, ...]
    session: int = 0

    @property
    def pose(self) -> tuple[float, float, float]:
        return self.x_m, self.y_m, self.theta_rad


class ScanMsg(NamedTuple):
    """One LIDAR sweep taken at the pose of the STATE with the same `t_s`. Beam i points at
    ``angle_min_rad + i * angle_step_rad`` in the robot frame from the sensor at `offset_m`."""

    seq: int
    t_s: float
    angle_min_rad: float
    angle_step_rad: float
    offset_m: tuple[float, float]
    ranges_mm: np.ndarray
    session: int = 0

    def ranges_m(self) -> np.ndarray:
        """Ranges in metres, `inf` where the beam had no return (as `robot.lidar.Scan` has)."""
        r = self.ranges_mm.astype(float) / 1000.0
        return np.where(self.ranges_mm == NO_RETURN_MM, np.inf, r)


class Wheels(NamedTuple):
    """The wheels' ground speeds for the next control step, m/s, forwards positive, and the
    sequence number of the STATE they answer (0: none), which a lockstep robot insists on."""

    seq: int
    v_left_mps: float
    v_right_mps: float
    reply_to: int = 0
    session: int = 0


Message = State | ScanMsg | Wheels


def encode(msg: Message) -> bytes:
    """The datagram carrying `msg`."""
    if isinstance(msg, Wheels):
        return HEADER.pack(MAGIC, VERSION, WHEELS, msg.session, msg.seq) + _WHEELS.pack(
            msg.v_left_mps, msg.v_right_mps, msg.reply_to)
    if isinstance(msg, State):
        gas = np.asarray(msg.gas_pct, dtype=_GAS)
        return (HEADER.pack(MAGIC, VERSION, STATE, msg.session, msg.seq)
                + _STATE.pack(msg.t_s, msg.x_m, msg.y_m, msg.theta_rad, msg.v_left_mps,
                              msg.v_right_mps, msg.ack, msg.flags, len(gas))
                + gas.tobytes())
    ranges = np.asarray(msg.ranges_mm, dtype=_RANGE)
    return (HEADER.pack(MAGIC, VERSION, SCAN, msg.session, msg.seq)
            + _SCAN.pack(msg.t_s, msg.angle_min_rad, msg.angle_step_rad, *msg.offset_m,
                         len(ranges))
            + ranges.tobytes())


def decode(data: bytes, accept: frozenset[int]) -> Message:
    """The message in `data` if it is well formed and of a type in `accept`; `Dropped` if not.

    Checks, in order: header present (truncated), magic, version, type, exact length
    (truncated or oversized) and that every float is finite.
    """
    if len(data) < HEADER.size:
        raise Dropped("truncated")
    magic, version, kind, session, seq = HEADER.unpack_from(data)
    if magic != MAGIC:
        raise Dropped("magic")
    if version != VERSION:
        raise Dropped("version")
    if kind not in accept:
        raise Dropped("type")
    body = memoryview(data)[HEADER.size:]
    if kind == WHEELS:
        _check_length(body, _WHEELS.size)
        v_left, v_right, reply_to = _WHEELS.unpack(body)
        _check_finite("WHEELS", ("v_left_mps", v_left), ("v_right_mps", v_right))
        return Wheels(seq, v_left, v_right, reply_to, session)
    fixed = _STATE if kind == STATE else _SCAN
    if len(body) < fixed.size:
        raise Dropped("truncated")
    head = fixed.unpack_from(body)
    item = _GAS if kind == STATE else _RANGE
    _check_length(body, fixed.size + head[-1] * item.itemsize)
    values = np.frombuffer(body, dtype=item, offset=fixed.size)
    if kind == SCAN:
        _check_finite("SCAN", *zip(_SCAN_FLOATS, head[:5], strict=True))
        return ScanMsg(seq, head[0], head[1], head[2], (head[3], head[4]), values.copy(),
                       session)
    _check_finite("STATE", *zip(_STATE_FLOATS, head[:6], strict=True))
    if not np.isfinite(values).all():
        i = int(np.argmin(np.isfinite(values)))
        raise Dropped("non_finite", f"STATE gas_pct[{i}]: {values[i]} is not a finite number")
    return State(seq, *head[:6], head[6], head[7], tuple(float(v) for v in values), session)


def _check_length(body: memoryview, size: int) -> None:
    if len(body) < size:
        raise Dropped("truncated")
    if len(body) > size:
        raise Dropped("oversized")


def _check_finite(kind: str, *fields: tuple[str, float]) -> None:
    for name, value in fields:
        if not math.isfinite(value):
            raise Dropped("non_finite", f"{kind} {name}: {value} is not a finite number")
