"""A study killed or stopped from outside: only its main process is signalled, as a service
manager, a batch scheduler or `kill PID` does. Its workers must not outlive it, the folder must be
free at once, and the resumed study must end with the store of a study never interrupted."""

from __future__ import annotations

import contextlib
import fcntl
import os
import random
import re
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from factory_sim.study import ResultStore, load_study, run_study
from factory_sim.study.store import LOCK_NAME

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="finds processes through /proc")

#: short shifts: a few milliseconds a run, a few seconds for the study, so kills land mid-study
STUDY = """\
kind: shift
seed: 21
repeats: 50
fixed: {hours: 0.5, layout: factory_grid.yaml}
grid:
  agvs: [1, 2, 3, 4]
"""
#: how long a process killed or stopped may take to be gone: far above what dying takes,
#: far below the minutes that orphaned workers used to live
GONE_WITHIN_S = 10.0


@pytest.fixture(scope="module")
def study_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("lifecycle") / "tiny.yaml"
    path.write_text(STUDY)
    return path


@pytest.fixture(scope="module")
def uninterrupted(study_file, tmp_path_factory) -> dict[str, tuple]:
    out = tmp_path_factory.mktemp("reference")
    with ResultStore(out) as store:
        run_study(load_study(study_file), store, workers=2)
    return runs_of(out)


def runs_of(folder: Path) -> dict[str, tuple]:
    db = sqlite3.connect(folder / "store.sqlite")
    try:
        return {k: (s, m, e) for k, s, m, e in
                db.execute("SELECT key, status, metrics, error FROM runs")}
    finally:
        db.close()


def stored_count(folder: Path) -> int:
    try:
        db = sqlite3.connect(f"file:{folder / 'store.sqlite'}?mode=ro", uri=True)
    except sqlite3.OperationalError:   # not created yet
        return 0
    try:
        return db.execute("SELECT count(*) FROM runs").fetchone()[0]
    except sqlite3.OperationalError:   # the schema is not written yet
        return 0
    finally:
        db.close()


def alive_processes_of(folder: Path) -> list[int]:
    """Processes, other than zombies, whose command line names `folder`: the study and the
    workers it forked, wherever they were adopted."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().split(b"\0")
            state = (entry / "stat").read_text().rpartition(")")[2].split()[0]
        except OSError:   # gone meanwhile
            continue
        if os.fsencode(folder) in cmdline and state != "Z":
            found.append(int(entry.name))
    return found


def children(pid: int) -> list[int]:
    kids = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        with contextlib.suppress(OSError):   # the thread ended meanwhile
            kids += [int(k) for k in (task / "children").read_text().split()]
    return kids


def lock_is_free(folder: Path) -> bool:
    if not folder.is_dir():   # killed before it made the folder
        return True
    fd = os.open(folder / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except BlockingIOError:
        return False
    finally:
        os.close(fd)


def wait_until_gone(folder: Path) -> list[int]:
    deadline = time.monotonic() + GONE_WITHIN_S
    while (left := alive_processes_of(folder)) and time.monotonic() < deadline:
        time.sleep(0.02)
    return left


def interrupt_repeatedly(study_file: Path, out: Path, signals: list[int], seed: int) -> list:
    """Start the study into `out` once per signal and send that signal to its main process
    alone at a random moment: half the time at any moment from its start (while it imports,
    plans or forks), half the time once it has stored a run of this attempt (workers busy).
    Checks after each: no process left, the folder free at once, the store sound."""
    command = [sys.executable, "-m", "factory_sim.cli", "study", str(study_file), "-o", str(out),
               "--workers", "2", "--quiet"]
    try:
        return _interrupt(command, out, signals, random.Random(seed))
    finally:   # whatever failed, leave no process of this test behind
        for pid in alive_processes_of(out):
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


def _interrupt(command: list[str], out: Path, signals: list[int], rng: random.Random) -> list:
    outcomes = []
    for i, signum in enumerate(signals):
        before = stored_count(out)
        # stderr to a file, not a pipe: a pipe stays open, and reading it blocks, while any
        # worker lives on
        err_file = out.parent / f"stderr_{i}.txt"
        with err_file.open("wb") as err_out:
            proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=err_out)
        if i % 2:
            while proc.poll() is None and stored_count(out) == before:
                time.sleep(0.005)
            time.sleep(rng.uniform(0.0, 0.15))
            assert children(proc.pid), "the study runs on worker processes"
        else:
            time.sleep(rng.uniform(0.0, 1.0))
        assert proc.poll() is None, "the study finished before it could be interrupted"
        os.kill(proc.pid, signum)          # the main process only, not its process group
        proc.wait()
        assert lock_is_free(out), "the folder is still locked once the study has ended"
        assert wait_until_gone(out) == [], "a worker outlived its study"
        if (out / "store.sqlite").exists():
            db = sqlite3.connect(out / "store.sqlite")
            assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)
            db.close()
        outcomes.append((i % 2, proc.returncode, err_file.read_text(), stored_count(out)))
    finished = subprocess.run(command, capture_output=True, text=True)
    assert finished.returncode == 0, finished.stderr
    return outcomes


@pytest.mark.slow
def test_sigkill_of_the_main_process_leaves_no_worker_and_the_study_resumes(
        study_file, uninterrupted, tmp_path):
    out = tmp_path / "out"
    outcomes = interrupt_repeatedly(study_file, out, [signal.SIGKILL] * 5, seed=7)
    assert all(code == -signal.SIGKILL for _, code, _, _ in outcomes)
    assert runs_of(out) == uninterrupted        # same runs, same metrics, each once


@pytest.mark.slow
def test_sigterm_or_sighup_stops_the_study_cleanly_and_it_resumes(
        study_file, uninterrupted, tmp_path):
    out = tmp_path / "out"
    signals = [signal.SIGTERM, signal.SIGTERM, signal.SIGHUP, signal.SIGTERM, signal.SIGTERM]
    outcomes = interrupt_repeatedly(study_file, out, signals, seed=8)
    total = len(uninterrupted)
    for (busy, code, err, count), signum in zip(outcomes, signals, strict=True):
        if code == -signum:   # the signal came before the study could handle it (at start-up)
            assert not busy
            continue
        assert code == 128 + signum
        name = signal.Signals(signum).name
        assert err.strip().splitlines() == [
            f"factory-sim: stopped by {name} with {count} of {total} runs stored; run the same "
            "command again to finish"]
    assert any(busy for busy, *_ in outcomes)
    assert runs_of(out) == uninterrupted


#: a study long enough under Dask to be interrupted at either moment
DASK_STUDY = STUDY.replace("repeats: 50", "repeats: 100")


def ctrl_c_under_dask(out: Path, moment) -> tuple[int, str]:
    """Start `study --dask local` as a terminal starts a command, in a process group of its
    own, and press Ctrl-C (SIGINT to the whole group) once `moment(pid)` holds; the exit code
    and stderr, once every process of the group is gone."""
    out.parent.joinpath("study.yaml").write_text(DASK_STUDY)
    script = Path(sys.executable).with_name("factory-sim")   # the command users type
    command = ([str(script)] if script.exists() else [sys.executable, "-m", "factory_sim.cli"])
    err_file = out.parent / "stderr.txt"
    with err_file.open("wb") as err_out:
        proc = subprocess.Popen([*command, "study", str(out.parent / "study.yaml"), "-o",
                                 str(out), "--dask", "local", "--workers", "2", "--quiet"],
                                stdout=subprocess.DEVNULL, stderr=err_out,
                                start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not moment(proc.pid) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert proc.poll() is None, "the study ended before Ctrl-C"
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=60)
        deadline = time.monotonic() + GONE_WITHIN_S
        while time.monotonic() < deadline and group_alive(proc.pid):
            time.sleep(0.05)
        assert not group_alive(proc.pid), "a Dask worker outlived its study"
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    return proc.returncode, err_file.read_text()


def group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
        return True
    except ProcessLookupError:
        return False


@pytest.mark.slow
@pytest.mark.parametrize("when", ["starting", "running"])
def test_ctrl_c_under_a_local_dask_cluster_is_one_line(tmp_path, when):
    """Ctrl-C reaches the Dask workers too. Whether it comes while the cluster starts (its
    workers spawned, none ready) or while runs are stored, the study says in one line how many
    runs it kept, exits 130, and no process of it is left."""
    pytest.importorskip("distributed")
    out = tmp_path / "out"
    if when == "starting":
        def moment(pid):
            return bool(children(pid)) and stored_count(out) == 0
    else:
        def moment(_pid):
            return stored_count(out) > 0
    code, err = ctrl_c_under_dask(out, moment)
    lines = err.strip().splitlines()
    assert code == 128 + signal.SIGINT, err
    assert re.fullmatch(r"factory-sim: interrupted with \d+ of 400 runs stored; run the same "
                        r"command again to finish", lines[-1]), err
    # Before it, only what a worker the Ctrl-C met while Python itself was still starting
    # prints as it dies (a known limit, docs/studies.md): never Dask's own tracebacks.
    assert not any(word in err for word in ("distributed", "tornado", "Nanny")), err
    if when == "running":
        assert len(lines) == 1, err
