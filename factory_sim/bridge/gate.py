"""The gate every received datagram passes: from the peer, well formed, in sequence, within the
robot's limits. Nothing refused reaches the robot or the controller, and each refusal is counted
under its reason so a run reports what it dropped."""

from __future__ import annotations

from .protocol import Dropped, Message, Wheels, decode

#: every reason a datagram can be dropped for, in the order they are checked
REASONS = ("sender", "truncated", "magic", "version", "type", "oversized", "non_finite",
           "over_limit", "stale", "late")


class Gate:
    """Admits one peer's stream of the message types in `accept`.

    `peer` is the only (host, port) accepted (None: any, for callers that check elsewhere).
    A sequence number must exceed the last one admitted, so duplicated, replayed and reordered
    datagrams are dropped as stale. WHEELS beyond `max_wheel_mps` in either wheel are refused
    outright rather than clipped: clipping one wheel changes the curve the controller asked
    for, and a controller asking for more than the robot can do is not one to obey. While
    `reply_window` is set (a lockstep robot sets it to the STATEs of its current step), a
    WHEELS must answer one of those STATEs: a late answer to an earlier step, or one to a STATE
    never sent, is dropped as late, so a repeated STATE cannot make the robot step twice.
    """

    def __init__(self, accept: frozenset[int], peer: tuple[str, int] | None = None, *,
                 max_wheel_mps: float | None = None) -> None:
        self.accept = accept
        self.peer = peer
        self.max_wheel_mps = max_wheel_mps
        self.reply_window: tuple[int, int] | None = None
        self.last_seq = 0
        self.received = 0
        self.accepted = 0
        self.dropped = dict.fromkeys(REASONS, 0)

    def admit(self, data: bytes, sender: tuple[str, int] | None = None) -> Message | None:
        """The message in `data`, or None when it is dropped (and counted)."""
        self.received += 1
        try:
            if self.peer is not None and sender != self.peer:
                raise Dropped("sender")
            msg = decode(data, self.accept)
            if (isinstance(msg, Wheels) and self.max_wheel_mps is not None
                    and max(abs(msg.v_left_mps), abs(msg.v_right_mps)) > self.max_wheel_mps):
                raise Dropped("over_limit")
            if msg.seq <= self.last_seq:
                raise Dropped("stale")
            if (isinstance(msg, Wheels) and self.reply_window is not None
                    and not self.reply_window[0] <= msg.reply_to <= self.reply_window[1]):
                raise Dropped("late")
        except Dropped as drop:
            self.dropped[drop.reason] += 1
            return None
        self.last_seq = msg.seq
        self.accepted += 1
        return msg

    def counts(self) -> dict:
        """Received, accepted and dropped per reason, JSON-ready."""
        return {"received": self.received, "accepted": self.accepted,
                "dropped": dict(self.dropped)}
