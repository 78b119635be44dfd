"""The simulator's end of the hardware-in-the-loop serial link, over a pair of pipes.

Each 40 ms step the simulator sends one inputs frame (`frames.py`) with the step's sequence
number and waits for the outputs frame that echoes it. Whatever goes wrong on the way, the step
is taken exactly once: a reply that fails its checks, an ask-again from the firmware (it lost
the inputs) or no reply for RESEND_AFTER_S makes the simulator send the same inputs again, and
the firmware answers inputs it has already stepped with that step's reply again. Replies to an
earlier step (to inputs sent twice) are counted as stale and skipped. A firmware that does not
answer in `HIL_MAX_TIMEOUTS` waits in a row is given up (`LinkLost`) with what it sent instead;
one that exits or stops reading closes the link (`LinkClosed`).
"""

from __future__ import annotations

import contextlib
import os
import select
import subprocess
import time
from dataclasses import dataclass

import numpy as np

from factory_sim.errors import FactorySimError
from factory_sim.limits import HIL_MAX_RESENDS, HIL_MAX_TIMEOUTS

from .frames import (
    ASK_AGAIN,
    OUTPUTS,
    OUTPUTS_PAYLOAD,
    FirmwareOutputs,
    FrameReader,
    decode_outputs,
    encode_inputs,
)

REPLY_TIMEOUT_S = 2.0   # one wait for a reply: a step on the AVR in simavr takes about 2 ms
RESEND_AFTER_S = 0.1    # no reply this long after the inputs: they, or its end, were lost


class LinkClosed(FactorySimError, RuntimeError):
    """The firmware's end of the link went away."""


class LinkLost(LinkClosed):
    """The firmware is there but does not answer: the link was given up."""


@dataclass
class SerialNoise:
    """Garbles bytes on the link, each with probability `rate`, into another byte drawn by a
    seeded generator: the link's tests and benchmarks inject it in both directions."""

    rate: float
    seed: int = 0

    def __post_init__(self):
        self.rng = np.random.default_rng(self.seed)
        self.garbled = 0

    def __call__(self, data: bytes) -> bytes:
        hit = self.rng.random(len(data)) < self.rate
        if not hit.any():
            return data
        out = np.frombuffer(data, np.uint8).copy()
        out[hit] ^= self.rng.integers(1, 256, int(hit.sum()), dtype=np.uint8)
        self.garbled += int(hit.sum())
        return out.tobytes()


@dataclass
class _Wait:
    """What came instead of the reply while waiting for one step."""

    bad: int = 0
    stale: int = 0
    asked: int = 0

    def reason(self) -> str:
        said = [f"{self.bad} frames that failed their checks" if self.bad else "",
                f"{self.stale} replies to another step" if self.stale else "",
                f"{self.asked} asks to send the step again" if self.asked else ""]
        return "sent " + ", ".join(s for s in said if s) if any(said) else "sent nothing"


class FirmwareLink:
    """A firmware process stepped through its standard input and output."""

    def __init__(self, command: list[str], timeout_s: float = REPLY_TIMEOUT_S,
                 record: bool = False, noise: SerialNoise | None = None):
        self.proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, bufsize=0)
        os.set_blocking(self.proc.stdin.fileno(), False)
        self.timeout_s = timeout_s
        self.noise = noise
        self.reader = FrameReader(OUTPUTS_PAYLOAD)
        self.steps = 0
        self.last = FirmwareOutputs()
        self.timeouts = 0
        self.stale = 0     # replies to an earlier step, come too late
        self.resends = 0   # inputs sent again
        #: with `record`, each step's inputs frame and the outputs it got, to replay a run
        #: against another build
        self.transcript: list[tuple[bytes, FirmwareOutputs]] | None = [] if record else None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def dropped(self) -> int:
        """Frames received from the firmware that failed their checks."""
        return self.reader.dropped

    def send(self, data: bytes) -> None:
        """Write to the firmware; one that stops reading is as gone as one that exits."""
        fd = self.proc.stdin.fileno()
        if self.noise is not None:
            data = self.noise(data)
        try:
            while data:
                _, ready, _ = select.select([], [fd], [], self.timeout_s)
                if not ready:
                    raise LinkClosed("the firmware stopped reading its input")
                data = data[os.write(fd, data):]
        except OSError as err:
            raise LinkClosed(f"the firmware stopped ({err})") from None

    def exchange(self, fractions, touch: bool, tag: int) -> FirmwareOutputs:
        """One step: send the inputs until their reply comes; LinkLost after
        HIL_MAX_TIMEOUTS waits in a row without it."""
        self.steps += 1
        data = encode_inputs(self.steps & 0xFF, fractions, touch, tag)
        wait = _Wait()
        for tries in range(HIL_MAX_TIMEOUTS):
            if tries:
                self.resends += 1
            out = self._reply(data, wait)
            if out is not None:
                break
            self.timeouts += 1
        else:
            raise LinkLost(f"gave up on the firmware link: no reply to step {self.steps} in "
                           f"{HIL_MAX_TIMEOUTS} waits of {self.timeout_s:g} s in a row "
                           f"(HIL_MAX_TIMEOUTS), the firmware {wait.reason()}")
        self.last = out
        if self.transcript is not None:
            self.transcript.append((data, out))
        return out

    def _reply(self, data: bytes, wait: _Wait) -> FirmwareOutputs | None:
        """Send `data` and wait for its reply, sending it again (at most HIL_MAX_RESENDS
        times) on a bad frame, an ask-again or RESEND_AFTER_S without a reply; None when
        none comes within the timeout."""
        self.send(data)
        fd = self.proc.stdout.fileno()
        sent = time.monotonic()
        deadline, resends = sent + self.timeout_s, 0
        while (now := time.monotonic()) < deadline:
            can_resend = resends < HIL_MAX_RESENDS
            wake = min(deadline, sent + RESEND_AFTER_S) if can_resend else deadline
            ready, _, _ = select.select([fd], [], [], max(0.0, wake - now))
            again = not ready
            if ready:
                out, again = self._read(fd, wait)
                if out is not None:
                    return out
            if again and can_resend and time.monotonic() < deadline:
                resends += 1
                self.resends += 1
                self.send(data)
                sent = time.monotonic()
        return None

    def _read(self, fd: int, wait: _Wait) -> tuple[FirmwareOutputs | None, bool]:
        """What the firmware sent: this step's reply if it came, and whether to send the
        inputs again (a frame failed its checks, or the firmware asked)."""
        got = os.read(fd, 4096)
        if not got:
            raise LinkClosed("the firmware closed the link")
        if self.noise is not None:
            got = self.noise(got)
        dropped, asked = self.reader.dropped, False
        for frame in self.reader.feed(got):
            out = decode_outputs(frame.payload) if frame.kind == OUTPUTS else None
            if frame.kind == ASK_AGAIN:
                wait.asked += 1
                asked = True
            elif out is None:
                self.reader.dropped += 1   # a value out of range, or a kind not taken
            elif frame.seq != self.steps & 0xFF:
                self.stale += 1
                wait.stale += 1
            else:
                return out, False
        wait.bad += self.reader.dropped - dropped
        return None, asked or self.reader.dropped > dropped

    def close(self) -> None:
        for pipe in (self.proc.stdin, self.proc.stdout):
            with contextlib.suppress(OSError):
                pipe.close()
        try:
            self.proc.wait(timeout=self.timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
