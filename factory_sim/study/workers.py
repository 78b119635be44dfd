"""Local worker processes that never outlive the study that started them.

A worker whose study is gone can only waste a core: its result has nowhere to go. Left alive it
did worse, keeping the result folder's lock and refusing the resume. So each worker, as it
starts, asks the kernel to kill it when its parent dies (Linux), and watches its parent itself
as well (every system, and a parent that died before the request was made). A worker ignores
Ctrl-C, which a terminal sends to the whole group: the study decides what an interrupt means
and ends its workers itself.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import sys
import threading
import time

#: how often a worker looks for its parent where the kernel does not tell it (seconds)
WATCH_PERIOD_S = 0.5
_PR_SET_PDEATHSIG = 1


def worker_start(parent: int | None) -> None:
    """The initializer of every worker: `parent` is the study's process id when it forks or
    spawns its workers itself, None when a fork server does (the worker's parent is then the
    server, which exits when the study does)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _kill_me_with_parent()
    parent = parent or os.getppid()
    if os.getppid() != parent:   # the study died before the request above was made
        os._exit(1)
    threading.Thread(target=_watch, args=(parent,), name="parent-watch", daemon=True).start()


def _kill_me_with_parent() -> None:
    """PR_SET_PDEATHSIG: the kernel sends SIGKILL to this process when its parent exits."""
    if not sys.platform.startswith("linux"):
        return
    libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def _watch(parent: int) -> None:
    """Exit once the parent is gone (the worker is then adopted by another process)."""
    while os.getppid() == parent:
        time.sleep(WATCH_PERIOD_S)
    os._exit(1)


def stop_workers(pool) -> None:
    """End a process pool's workers now, runs in flight included: a stopped study stores
    nothing more, so waiting for those runs would only keep the folder's lock longer."""
    processes = list((pool._processes or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.kill()
    for process in processes:
        process.join()
