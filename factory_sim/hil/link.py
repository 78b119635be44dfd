"""The simulator's end of the kit's hardware-in-the-loop serial link, over a pair of pipes.

A frame is a channel letter ('G'-'Z' or 'g'-'z') and 8 upper-case hex digits. Each 40 ms step
the simulator sends the line sensors and microswitch ('I'), the tag type the RFID reader sees
('t') and go ('G', with the step's sequence number); the firmware answers with its motor PWMs
('M', 'Q'), magnet ('L'), crossings ('X'), the frames it dropped ('K') and, last, its state
('s', which echoes the sequence number). Malformed or truncated frames are counted and dropped,
and a reply that does not come within the timeout is counted and skipped: the robot keeps its
last outputs, so a bad link degrades the run but never hangs it. A firmware that exits or stops
reading closes the link.
"""

from __future__ import annotations

import contextlib
import os
import re
import select
import subprocess
import time
from dataclasses import dataclass, replace

FRAME_DIGITS = 8
SENSOR_BITS, SENSOR_MAX, TOUCH_BIT = 6, 63, 31
STATES = ("running", "finished", "error")
REPLY_CHANNELS = frozenset("MQLXK")   # and "s", which ends a reply
_FRAME = re.compile(r"[G-Zg-z][0-9A-F]{8}")
_CLEAN = re.compile(r"(?:[G-Zg-z][0-9A-F]{8}|[ \r\n])*")


class LinkClosed(RuntimeError):
    """The firmware's end of the link went away."""


def is_channel(c: str) -> bool:
    return "G" <= c <= "Z" or "g" <= c <= "z"


def frame(channel: str, value: int) -> bytes:
    """One frame; negative values are sent in two's complement."""
    return f"{channel}{value & 0xFFFFFFFF:08X}".encode()


class FrameReader:
    """Splits a byte stream into frames by the firmware's own rules (firmware/src/frames.c)."""

    def __init__(self):
        self.channel: str | None = None
        self.digits = ""
        self.dropped = 0

    def feed(self, data: bytes) -> list[tuple[str, int]]:
        text = data.decode("latin-1")
        if self.channel is None and _CLEAN.fullmatch(text):   # the usual case, at C speed
            return [(f[0], int(f[1:], 16)) for f in _FRAME.findall(text)]
        out = []
        for c in text:
            if self.channel is None:
                if is_channel(c):
                    self.channel, self.digits = c, ""
                elif c not in " \r\n":
                    self.dropped += 1
            elif c in "0123456789ABCDEF":
                self.digits += c
                if len(self.digits) == FRAME_DIGITS:
                    out.append((self.channel, int(self.digits, 16)))
                    self.channel = None
            else:
                self.dropped += 1   # broken off: a new frame may start here
                self.channel, self.digits = (c if is_channel(c) else None), ""
        return out


def _signed(value: int) -> int:
    return value - (1 << 32) if value & 0x80000000 else value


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


def decode_reply(got: dict[str, int], last: FirmwareOutputs) -> FirmwareOutputs:
    """The outputs a step's reply frames give (its 's' frame included); a frame that was lost
    keeps its value from `last`."""
    status = got["s"]
    state = status & 0xFF
    return replace(
        last, left_pwm=_signed(got["M"]) if "M" in got else last.left_pwm,
        right_pwm=_signed(got["Q"]) if "Q" in got else last.right_pwm,
        magnet=bool(got["L"]) if "L" in got else last.magnet,
        crossings=got.get("X", last.crossings), dropped=got.get("K", last.dropped),
        state=STATES[state] if state < len(STATES) else "error",
        route=status >> 8 & 0xFF, action=status >> 16 & 0xFF)


def sensor_frame(fractions, touch: bool) -> int:
    """The 'I' value: each sensor's black fraction as 6 bits, IR1 lowest, the switch on top."""
    value = 0
    for i, f in enumerate(fractions):
        value |= min(SENSOR_MAX, max(0, round(float(f) * SENSOR_MAX))) << (SENSOR_BITS * i)
    return value | int(touch) << TOUCH_BIT


class FirmwareLink:
    """A firmware process stepped through its standard input and output."""

    def __init__(self, command: list[str], timeout_s: float = 2.0, record: bool = False):
        self.proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, bufsize=0)
        os.set_blocking(self.proc.stdin.fileno(), False)
        self.timeout_s = timeout_s
        self.reader = FrameReader()
        self.seq = 0
        self.last = FirmwareOutputs()
        self.timeouts = 0
        self.stale = 0     # replies to an earlier step, come too late
        self._got: dict[str, int] = {}
        #: with `record`, each step's frames sent and the outputs they got, to replay a run
        #: against another build
        self.transcript: list[tuple[bytes, FirmwareOutputs | None]] | None = [] if record else None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def dropped(self) -> int:
        """Malformed or truncated frames received from the firmware."""
        return self.reader.dropped

    def send(self, data: bytes) -> None:
        """Write to the firmware; one that stops reading is as gone as one that exits."""
        fd = self.proc.stdin.fileno()
        try:
            while data:
                _, ready, _ = select.select([], [fd], [], self.timeout_s)
                if not ready:
                    raise LinkClosed("the firmware stopped reading its input")
                data = data[os.write(fd, data):]
        except OSError as err:
            raise LinkClosed(f"the firmware stopped ({err})") from None

    def exchange(self, fractions, touch: bool, tag: int) -> FirmwareOutputs | None:
        """One step: send the inputs, wait for the reply; None (counted) when none comes."""
        self.seq = (self.seq + 1) & 0xFF
        data = frame("I", sensor_frame(fractions, touch)) + frame("t", tag) + frame("G", self.seq)
        self.send(data + b"\n")
        out = self._reply()
        if self.transcript is not None:
            self.transcript.append((data, out))
        return out

    def _reply(self) -> FirmwareOutputs | None:
        """The reply to this step, or None when it does not come in time: a firmware that
        chatters without ever ending its reply is timed out too."""
        fd = self.proc.stdout.fileno()
        deadline = time.monotonic() + self.timeout_s
        while True:
            left = deadline - time.monotonic()
            ready, _, _ = select.select([fd], [], [], max(0.0, left))
            if not ready or left <= 0:
                self.timeouts += 1
                return None
            data = os.read(fd, 4096)
            if not data:
                raise LinkClosed("the firmware closed the link")
            for channel, value in self.reader.feed(data):
                if channel in REPLY_CHANNELS:
                    self._got[channel] = value
                    continue
                if channel != "s":
                    self.reader.dropped += 1   # a channel the simulator does not take
                    continue
                got, self._got = {**self._got, "s": value}, {}
                if value >> 24 != self.seq:
                    self.stale += 1
                    continue
                self.last = decode_reply(got, self.last)
                return self.last

    def close(self) -> None:
        for pipe in (self.proc.stdin, self.proc.stdout):
            with contextlib.suppress(OSError):
                pipe.close()
        try:
            self.proc.wait(timeout=self.timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
