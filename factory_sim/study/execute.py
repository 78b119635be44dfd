"""Running a study's unfinished runs on local worker processes or a Dask cluster.

Both backends keep a bounded number of runs in flight (a few per worker), so a study of a million
runs costs no more memory than one of a hundred and an interrupted study loses at most the runs
in flight. Outcomes are stored as they arrive, in whatever order the workers finish: the store is
keyed by run, so order does not matter to it, and the report reads it in plan order.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass

from factory_sim.errors import FactorySimError

from .runs import execute
from .spec import Run, Study
from .store import ResultStore
from .workers import stop_workers, worker_start

#: the Dask address schemes that dial a host and port
NETWORK_SCHEMES = ("tcp", "tls", "ws", "wss")
#: runs kept in flight per worker: enough to hide the hand-over, few enough to lose little
IN_FLIGHT_PER_WORKER = 4


class StudyError(FactorySimError, ValueError):
    """A study that cannot be run as asked (a missing extra, an unreachable cluster)."""


class WorkerLost(StudyError):
    """A local worker process died under a run; the runs stored before stay stored."""


@dataclass(frozen=True)
class StudyProgress:
    """How a study's runs stand after `run_study`."""

    total: int
    already_stored: int
    ran: int
    failed: int


def run_study(study: Study, store: ResultStore, *, workers: int | None = None,
              dask: str | None = None,
              progress: Callable[[int, int], None] | None = None,
              notice: Callable[[str], None] | None = None,
              in_process: bool = False) -> StudyProgress:
    """Run every run of `study` that `store` does not hold yet, storing each as it finishes.

    `workers` defaults to every core; `dask` is a scheduler address or "local" for a local
    cluster of `workers` processes. `progress(done, total)` is called as runs finish, and
    `notice(text)` once the study starts, if starting it changes what the folder reports
    (another seed's plan replaced: `ResultStore.seed_change`). With `in_process` and one
    worker, runs run in this process (a sweep's callable then need not pickle).
    """
    check_backend(dask)
    workers = workers or os.cpu_count() or 1
    # A cluster is reached before the folder is touched, so one that cannot be leaves the
    # folder's plan as it was; none is started when every run is stored already.
    missing = any(r.key not in store.finished_keys() for r in study.runs)
    with _connect(dask, workers) if dask is not None and missing else nullcontext() as client:
        return _run(study, store, workers, client, progress, notice, in_process)


def _run(study: Study, store: ResultStore, workers: int, client, progress, notice,
         in_process: bool) -> StudyProgress:
    store.lock()
    store.check_kind(study)
    change = store.seed_change(study)
    store.begin(study)
    if change is not None and notice is not None:
        notice(change)
    stored = store.finished_keys()
    pending = [r for r in study.runs if r.key not in stored]
    already = len(study.runs) - len(pending)
    counts = {"ran": 0, "failed": 0}

    def finished(run: Run, outcome) -> None:
        status, payload, wall_s = outcome
        store.record(run.key, status, payload, wall_s)
        counts["ran"] += 1
        counts["failed"] += status != "ok"
        if progress is not None:
            progress(already + counts["ran"], len(study.runs))

    if progress is not None:
        progress(already, len(study.runs))
    kind = study.runner or study.kind
    if pending:
        if client is None:
            _run_local(kind, pending, workers, finished, in_process)
        else:
            _run_dask(kind, pending, client, finished)
    return StudyProgress(total=len(study.runs), already_stored=already, ran=counts["ran"],
                         failed=counts["failed"])


def check_backend(dask: str | None) -> None:
    """Refuse, before anything is stored, a backend this machine cannot start or an address
    that names no scheduler."""
    if dask is not None:
        _distributed()
        if dask != "local":
            _check_address(dask)


def _check_address(address: str) -> None:
    """A scheduler address Dask can dial: a known scheme, and a host and port for the network
    ones (`tcp://host:8786`)."""
    from distributed.comm.addressing import parse_address, parse_host_port
    from distributed.comm.registry import get_backend
    try:
        scheme, location = parse_address(address, strict=False)
        get_backend(scheme)
        if scheme in NETWORK_SCHEMES:
            _, port = parse_host_port(location)
            if not 1 <= port <= 65535:
                raise ValueError(f"port {port} is not from 1 to 65535")
    except (ValueError, TypeError) as err:
        raise StudyError(f"dask: {address!r} is not a scheduler address ({err}); write "
                         "tcp://HOST:PORT, or local") from None


def _distributed():
    """Dask's distributed package, which only the `dask` extra installs."""
    try:
        import distributed
    except ImportError:
        raise StudyError("dask: needs the dask extra: pip install 'factory-sim[dask]'") from None
    return distributed


def _run_local(kind, runs: list[Run], workers: int, finished, in_process: bool) -> None:
    if in_process and workers == 1:
        for run in runs:
            finished(run, execute(kind, run.inputs, run.seed))
        return
    context = _context()
    parent = None if context.get_start_method() == "forkserver" else os.getpid()
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=worker_start, initargs=(parent,))
    queue = iter(runs)
    in_flight = {}

    def top_up() -> None:
        while len(in_flight) < workers * IN_FLIGHT_PER_WORKER:
            run = next(queue, None)
            if run is None:
                return
            in_flight[pool.submit(execute, kind, run.inputs, run.seed)] = run

    try:
        top_up()
        while in_flight:
            done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
            for future in done:
                finished(in_flight.pop(future), future.result())
            top_up()
    except BrokenProcessPool:
        stop_workers(pool)
        raise WorkerLost("a worker process died (killed from outside, or out of memory); the "
                         "runs it had were not stored") from None
    except BaseException:
        stop_workers(pool)
        raise
    pool.shutdown()


def _context():
    """How worker processes start. Forked from this process, which has imported the simulator
    already, a worker starts in milliseconds rather than the second an import takes; forking is
    safe only while no other thread runs here (a thread holding a lock at the fork would leave
    it locked in the worker for ever), so otherwise, and off Linux, workers come from a clean
    server process that imports the simulator once."""
    if sys.platform.startswith("linux") and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(["factory_sim.study.runs"])
        return context
    return multiprocessing.get_context("spawn")


@contextmanager
def _connect(address: str, workers: int):
    """A Dask client of the scheduler at `address`, or of a local cluster of `workers`."""
    distributed = _distributed()
    cluster = None
    try:
        if address == "local":
            with _ctrl_c_held():
                cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                                   processes=True, dashboard_address=None,
                                                   silence_logs=logging.ERROR,
                                                   preload=["factory_sim.spawned"])
            client = distributed.Client(cluster)
        else:
            client = distributed.Client(address, timeout="10s")
    except BaseException as err:
        if cluster is not None:
            cluster.close()
        if isinstance(err, OSError | TimeoutError | ValueError):
            raise StudyError(f"dask: cannot reach the scheduler at {address}: {err}") from None
        raise
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


@contextmanager
def _ctrl_c_held():
    """Take a Ctrl-C pressed while a local cluster starts once it is up. Interrupted half-way,
    the cluster is left to Dask's exit handler, which fails on the workers still starting and
    prints its traceback; once up, it is closed as after any interrupt. (Its worker processes
    ignore Ctrl-C, `factory_sim.spawned`, once they have imported that far: a worker the Ctrl-C
    reaches sooner dies, the start fails, and that failure is the interrupt's.)"""
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield
        return
    pressed = []
    signal.signal(signal.SIGINT, lambda *_: pressed.append(True))
    try:
        yield
    except Exception:
        if not pressed:
            raise
        # the Ctrl-C reached a worker before it could ignore it: the start failed for that
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if pressed:
        raise KeyboardInterrupt


def _run_dask(kind, runs: list[Run], client, finished) -> None:
    from distributed import as_completed
    slots = max(sum(client.nthreads().values()), 1) * IN_FLIGHT_PER_WORKER
    queue = iter(runs)
    by_key = {}

    def submit(pool) -> None:
        run = next(queue, None)
        if run is not None:
            future = client.submit(execute, kind, run.inputs, run.seed,
                                   key=f"factory-sim-run-{run.key}", pure=False)
            by_key[future.key] = run
            pool.add(future)

    pool = as_completed()
    for _ in range(slots):
        submit(pool)
    for future in pool:
        finished(by_key.pop(future.key), future.result())
        future.release()
        submit(pool)
