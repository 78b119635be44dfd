"""The HiL frames, format version 2, as `firmware/src/frames.h` defines them.

A frame is `0x00, COBS(version, kind, sequence, payload, CRC-16), 0x00`: COBS leaves no zero
inside a frame, so a reader that lost its place finds the next frame at the next zero; the
CRC-16/CCITT-FALSE over version, kind, sequence and payload catches what garbling leaves; and
every frame one side receives has one length, so a delimiter garbled into data shows at the
next byte. A frame that fails any check, or holds a value out of its range, is dropped and
counted, never used.
"""

from __future__ import annotations

import binascii
from dataclasses import dataclass

VERSION = 2
DELIMITER = b"\x00"
INPUTS, OUTPUTS, ASK_AGAIN = b"I"[0], b"O"[0], b"N"[0]
HEADER, CRC = 3, 2                      # version, kind, sequence; CRC-16
INPUTS_PAYLOAD, OUTPUTS_PAYLOAD = 7, 11
SENSOR_MAX, PWM_MAX, CROSSINGS_MAX = 63, 255, 15
STATES = ("running", "finished", "error")


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (polynomial 0x1021, initial value 0xFFFF), the firmware's."""
    return binascii.crc_hqx(data, 0xFFFF)


def cobs_encode(data: bytes) -> bytes:
    """Consistent overhead byte stuffing: each zero becomes the distance to the next one."""
    out = bytearray()
    for block in data.split(b"\x00"):   # blocks are short: no 254-byte runs to split
        out.append(len(block) + 1)
        out += block
    return bytes(out)


def cobs_decode(data: bytes) -> bytes | None:
    """The bytes `cobs_encode` made `data` from, or None when `data` is no COBS."""
    out, i = bytearray(), 0
    while i < len(data):
        code = data[i]
        if code == 0 or i + code > len(data):
            return None
        out += data[i + 1:i + code]
        i += code
        if i < len(data) and code < 0xFF:
            out.append(0)
    return bytes(out)


def encode(kind: int, seq: int, payload: bytes) -> bytes:
    """One frame, delimiters included."""
    body = bytes((VERSION, kind, seq)) + payload
    return DELIMITER + cobs_encode(body + crc16(body).to_bytes(CRC, "big")) + DELIMITER


@dataclass(frozen=True)
class Frame:
    """A frame that passed the framing checks (length, COBS, CRC, version)."""

    kind: int
    seq: int
    payload: bytes


class FrameReader:
    """Splits a byte stream into frames of one body length, as `frame_feed` in
    firmware/src/frames.c does: a bad frame is counted in `dropped`, never returned."""

    def __init__(self, payload_len: int):
        self.encoded_len = HEADER + payload_len + CRC + 1
        self.pending = bytearray()
        self.run = 0   # bytes since the last delimiter
        self.dropped = 0

    def feed(self, data: bytes) -> list[Frame]:
        frames = []
        *ended, rest = data.split(DELIMITER)
        for chunk in ended:
            self._add(chunk)
            if 0 < self.run <= self.encoded_len:
                frame = self._frame(bytes(self.pending))
                if frame is None:
                    self.dropped += 1
                else:
                    frames.append(frame)
            self.pending.clear()
            self.run = 0
        self._add(rest)
        return frames

    def _add(self, chunk: bytes) -> None:
        """A frame longer than any lost its end: it is dropped at the byte too many, and so
        is each frame's length more before the next delimiter (one whose start was lost)."""
        per = self.encoded_len + 1
        before, self.run = self.run, self.run + len(chunk)
        self.dropped += self.run // per - before // per
        if self.run <= self.encoded_len:
            self.pending += chunk

    def _frame(self, chunk: bytes) -> Frame | None:
        body = cobs_decode(chunk) if len(chunk) == self.encoded_len else None
        if body is None:
            return None
        if crc16(body[:-CRC]) != int.from_bytes(body[-CRC:], "big") or body[0] != VERSION:
            return None
        return Frame(body[1], body[2], body[HEADER:-CRC])


# --- the messages -------------------------------------------------------------------------

@dataclass(frozen=True)
class FirmwareOutputs:
    """What the firmware set in one step."""

    left_pwm: int = 0
    right_pwm: int = 0
    magnet: bool = False
    crossings: int = 0
    state: str = "running"
    route: int = 0
    action: int = 0
    dropped: int = 0   # frames the firmware has dropped so far


def sensor_levels(fractions) -> bytes:
    """Each sensor's black fraction as 6-bit darkness, IR1 first."""
    return bytes(min(SENSOR_MAX, max(0, round(float(f) * SENSOR_MAX))) for f in fractions)


def encode_inputs(seq: int, fractions, touch: bool, tag: int) -> bytes:
    """A step's inputs frame: the five sensors, the microswitch and the tag the reader sees."""
    return encode(INPUTS, seq, sensor_levels(fractions) + bytes((int(touch), tag)))


def encode_outputs(seq: int, out: FirmwareOutputs) -> bytes:
    """A step's outputs frame, as the firmware writes it (for stand-in firmwares in tests)."""
    payload = (out.left_pwm.to_bytes(2, "big", signed=True)
               + out.right_pwm.to_bytes(2, "big", signed=True)
               + bytes((int(out.magnet), out.crossings, STATES.index(out.state), out.route,
                        out.action)) + out.dropped.to_bytes(2, "big"))
    return encode(OUTPUTS, seq, payload)


def decode_outputs(payload: bytes) -> FirmwareOutputs | None:
    """An outputs frame's payload, or None when a value is out of its range: PWM beyond
    ±PWM_MAX, a magnet or state that is none, more crossings than an action counts."""
    left, right = (int.from_bytes(payload[i:i + 2], "big", signed=True) for i in (0, 2))
    magnet, crossings, state, route, action = payload[4:9]
    if max(abs(left), abs(right)) > PWM_MAX or magnet > 1 or crossings > CROSSINGS_MAX \
            or state >= len(STATES):
        return None
    return FirmwareOutputs(left, right, bool(magnet), crossings, STATES[state], route, action,
                           int.from_bytes(payload[9:11], "big"))
