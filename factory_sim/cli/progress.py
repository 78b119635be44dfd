"""Progress of long work on stderr: a bar redrawn in place on a terminal, and plain lines every
few seconds in a log or a pipe, where a bar's carriage returns would pile up into one line that
only appears at the end."""

from __future__ import annotations

import sys
import time

#: seconds between two progress lines in a log: often enough to see work move, rarely enough
#: that an hour's study writes a few hundred lines, not thousands
LINE_EVERY_S = 5.0
BAR_WIDTH = 30


def progress_bar(label: str, quiet: bool = False, *, stream=None, clock=time.monotonic,
                 every_s: float = LINE_EVERY_S) -> Progress | None:
    """A `progress(done, total)` callable for long work, or None with `quiet`."""
    if quiet:
        return None
    return Progress(label, sys.stderr if stream is None else stream, clock, every_s)


class Progress:
    """Shows done/total, the time elapsed and the time left. The time left is estimated from
    the rate since the first call, so work done before (a resumed study's stored runs) does not
    count as fast progress."""

    def __init__(self, label: str, stream, clock, every_s: float) -> None:
        self.label, self.stream, self.clock, self.every_s = label, stream, clock, every_s
        self.terminal = stream.isatty()
        self._first: tuple[float, int] | None = None
        self._last_line: float | None = None
        self._mid_line = False

    def __call__(self, done: int, total: int) -> None:
        now = self.clock()
        if self._first is None:
            self._first = (now, done)
        if self.terminal:
            self._draw_bar(done, total, now)
        elif (done >= total or self._last_line is None
              or now - self._last_line >= self.every_s):
            self._last_line = now
            print(self.line(done, total, now), file=self.stream, flush=True)

    def line(self, done: int, total: int, now: float) -> str:
        """`agv_count: 12/60, 0:31 elapsed, 2:04 left` (`done in 2:35` at the end)."""
        t0 = self._first[0]
        if done >= total:
            return f"{self.label}: {done}/{total}, done in {_clock(now - t0)}"
        left = self.time_left(done, total, now)
        return (f"{self.label}: {done}/{total}, {_clock(now - t0)} elapsed"
                + ("" if left is None else f", {_clock(left)} left"))

    def time_left(self, done: int, total: int, now: float) -> float | None:
        """Seconds left at the rate since the first call; None before anything was done."""
        t0, done0 = self._first
        if done <= done0 or done >= total:
            return None
        return (now - t0) / (done - done0) * (total - done)

    def break_line(self) -> None:
        """End a bar drawn half-way, so that a message can follow on a line of its own."""
        if self._mid_line:
            print(file=self.stream, flush=True)
            self._mid_line = False

    def _draw_bar(self, done: int, total: int, now: float) -> None:
        filled = BAR_WIDTH * done // max(total, 1)
        left = self.time_left(done, total, now)
        eta = "" if left is None else f" {_clock(left)} left"
        self._mid_line = done < total
        print(f"\r{self.label} [{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {done}/{total}"
              f"{eta}\033[K", end="" if self._mid_line else "\n", file=self.stream, flush=True)


def _clock(seconds: float) -> str:
    """m:ss, or h:mm:ss from an hour."""
    s = int(seconds)
    h, m = divmod(s // 60, 60)
    return f"{h}:{m:02d}:{s % 60:02d}" if h else f"{m}:{s % 60:02d}"


def add_quiet_option(parser) -> None:
    """`--quiet`, for the commands that show progress."""
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress on stderr (shown as a bar on a terminal, else as a "
                        f"line every {LINE_EVERY_S:g} s)")
