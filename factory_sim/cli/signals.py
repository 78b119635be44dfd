"""SIGTERM and SIGHUP, what service managers, batch schedulers and a closed terminal send, end
a long command as Ctrl-C does, so that what the command has done is kept and said."""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

#: the signals that stop a command as Ctrl-C does
STOP_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


class Stopped(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised where the command was."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


@contextmanager
def stopped_by_signals():
    """Raise `Stopped` on SIGTERM and SIGHUP inside the block. A second such signal while
    stopping ends the process at once."""
    def stop(signum, _frame):
        for name in STOP_SIGNALS:
            signal.signal(name, signal.SIG_DFL)
        raise Stopped(signum)

    with _handling(stop):
        yield


@contextmanager
def stop_event_on_signals(event: threading.Event):
    """Set `event` on SIGTERM and SIGHUP inside the block, for a loop that checks it between
    two steps: it ends as on Ctrl-C, and no step is cut in half (a datagram sent, not
    counted). A second such signal ends the process at once."""
    def stop(_signum, _frame):
        for name in STOP_SIGNALS:
            signal.signal(name, signal.SIG_DFL)
        event.set()

    with _handling(stop):
        yield


@contextmanager
def _handling(handler):
    before = {name: signal.signal(name, handler) for name in STOP_SIGNALS}
    try:
        yield
    finally:
        for name, old in before.items():
            signal.signal(name, old)
