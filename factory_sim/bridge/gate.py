"""The gate every received datagram passes: from the peer, well formed, every value within its
bounds, in sequence within the peer's session. Nothing refused reaches the robot or the
controller, and each refusal is counted under its reason (the first line of each kind kept, to
say which field and bound), so a run reports what it dropped."""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

from .protocol import (
    FLAG_CONTACT,
    FLAG_WATCHDOG,
    Dropped,
    Message,
    ScanMsg,
    State,
    Wheels,
    decode,
    in_serial_range,
    newer,
)

#: every reason a datagram can be dropped for, in the order they are checked
REASONS = ("sender", "truncated", "magic", "version", "type", "oversized", "non_finite",
           "out_of_range", "over_limit", "old_session", "stale", "late")
#: a robot's clock beyond this (31 years) is garbage, not a long run
MAX_CLOCK_S = 1e9
#: gas readings are on the 0-100 scale; the low-pass filter may overshoot a step a little
GAS_RANGE_PCT = (-10.0, 110.0)
#: a sensor mounted further than this from the robot's centre is not on the robot
MAX_SENSOR_OFFSET_M = 2.0
#: sessions of the peer remembered with their last seq, so a late datagram of one is not taken
#: for a new session
PAST_SESSIONS = 16
_KNOWN_FLAGS = FLAG_WATCHDOG | FLAG_CONTACT


@dataclass(frozen=True)
class Bounds:
    """What a receiver knows the values must lie within: the floor ((x0, y0), (x1, y1)) a
    STATE's position must be on (None: anywhere finite), and the wheel speed limit (m/s) a
    WHEELS command, or a STATE's applied speeds, must keep to (None: any finite)."""

    floor: tuple[tuple[float, float], tuple[float, float]] | None = None
    max_wheel_mps: float | None = None

    def check(self, msg: Message) -> None:
        """`Dropped` (out_of_range or over_limit) naming the first field beyond its bound."""
        if isinstance(msg, Wheels):
            self._wheels("WHEELS", msg.v_left_mps, msg.v_right_mps)
            return
        kind = "STATE" if isinstance(msg, State) else "SCAN"
        _within(kind, "t_s", msg.t_s, 0.0, MAX_CLOCK_S, "s")
        if isinstance(msg, ScanMsg):
            _within(kind, "angle_min_rad", msg.angle_min_rad, -2 * math.pi, 2 * math.pi, "rad")
            span = abs(msg.angle_step_rad) * max(len(msg.ranges_mm) - 1, 0)
            _within(kind, "angle_step_rad x (n - 1)", span, 0.0, 2 * math.pi, "rad")
            for name, v in zip(("offset_x_m", "offset_y_m"), msg.offset_m, strict=True):
                _within(kind, name, v, -MAX_SENSOR_OFFSET_M, MAX_SENSOR_OFFSET_M, "m")
            return
        if self.floor is not None:
            (x0, y0), (x1, y1) = self.floor
            _within(kind, "x_m", msg.x_m, x0, x1, "m (the floor)")
            _within(kind, "y_m", msg.y_m, y0, y1, "m (the floor)")
        _within(kind, "theta_rad", msg.theta_rad, -math.pi, math.pi, "rad")
        self._wheels(kind, msg.v_left_mps, msg.v_right_mps)
        if msg.flags & ~_KNOWN_FLAGS:
            raise Dropped("out_of_range", f"STATE flags: {msg.flags:#06x} sets bits other "
                          f"than {_KNOWN_FLAGS:#06x}")
        for i, v in enumerate(msg.gas_pct):
            _within(kind, f"gas_pct[{i}]", v, *GAS_RANGE_PCT, "(0-100 scale)")

    def _wheels(self, kind: str, v_left: float, v_right: float) -> None:
        if self.max_wheel_mps is None:
            return
        for name, v in (("v_left_mps", v_left), ("v_right_mps", v_right)):
            if abs(v) > self.max_wheel_mps:
                raise Dropped("over_limit", f"{kind} {name}: {v:g} m/s is beyond the robot's "
                              f"wheel limit of {self.max_wheel_mps:g} m/s")


def _within(kind: str, name: str, value: float, low: float, high: float, unit: str) -> None:
    if not low <= value <= high:
        raise Dropped("out_of_range", f"{kind} {name}: {value:g} is outside "
                      f"[{low:g}, {high:g}] {unit}")


class Gate:
    """Admits one peer's stream of the message types in `accept`.

    `peer` is the only (host, port) accepted (None: any, for callers that check elsewhere).
    Every value must lie within `bounds`. WHEELS beyond the wheel limit are refused outright
    rather than clipped: clipping one wheel changes the curve the controller asked for, and a
    controller asking for more than the robot can do is not one to obey.

    Sequence numbers are compared as serial numbers (RFC 1982) within the peer's session: a
    datagram must be newer than the last one admitted of its session, so duplicated, replayed
    and reordered datagrams are dropped (stale, or old_session for a session since replaced),
    and 2**32 - 1 is followed by 0. A datagram of a session never seen before is the peer
    restarted: the new session becomes the current one whatever its seq. A replaced session
    that sends something newer than its last becomes current again, so no single datagram,
    not even one of a stray session, can lock the live peer out.

    While `reply_window` is set (a lockstep robot sets it to the STATEs of its current step),
    a WHEELS must answer one of those STATEs: a late answer to an earlier step, or one to a
    STATE never sent, is dropped as late, so a repeated STATE cannot make the robot step twice.
    """

    def __init__(self, accept: frozenset[int], peer: tuple[str, int] | None = None, *,
                 bounds: Bounds | None = None) -> None:
        self.accept = accept
        self.peer = peer
        self.bounds = bounds or Bounds()
        self.reply_window: tuple[int, int] | None = None
        self.session: int | None = None
        self.last_seq: int | None = None
        self.sessions = 0
        self.received = 0
        self.accepted = 0
        self.dropped = dict.fromkeys(REASONS, 0)
        #: the first drop of each reason that has a field to name, as one line
        self.notes: dict[str, str] = {}
        self._last: OrderedDict[int, int] = OrderedDict()   # session -> its last seq admitted

    @property
    def ack(self) -> int:
        """The sequence number of the last datagram admitted, 0 before any."""
        return 0 if self.last_seq is None else self.last_seq

    def admit(self, data: bytes, sender: tuple[str, int] | None = None) -> Message | None:
        """The message in `data`, or None when it is dropped (and counted)."""
        self.received += 1
        try:
            if self.peer is not None and sender != self.peer:
                raise Dropped("sender")
            msg = decode(data, self.accept)
            self.bounds.check(msg)
            last = self._last.get(msg.session)
            if last is not None and not newer(msg.seq, last):
                raise Dropped("stale" if msg.session == self.session else "old_session")
            if (isinstance(msg, Wheels) and self.reply_window is not None
                    and not in_serial_range(msg.reply_to, *self.reply_window)):
                raise Dropped("late")
        except Dropped as drop:
            self.dropped[drop.reason] += 1
            if drop.detail:
                self.notes.setdefault(drop.reason, drop.detail)
            return None
        if last is None:
            self.sessions += 1
        self.session = msg.session
        self._last[msg.session] = msg.seq
        self._last.move_to_end(msg.session)
        if len(self._last) > PAST_SESSIONS + 1:
            self._last.popitem(last=False)
        self.last_seq = msg.seq
        self.accepted += 1
        return msg

    def counts(self) -> dict:
        """Received, accepted, sessions opened and dropped per reason, JSON-ready."""
        return {"received": self.received, "accepted": self.accepted,
                "sessions": self.sessions, "dropped": dict(self.dropped),
                "drop_notes": dict(self.notes)}
