"""The result store of a study: one SQLite file under the study's output folder.

SQLite, from the standard library, because its transactions are atomic and durable on their own:
a result is one committed row or nothing, whenever the process dies (SIGKILL included), and
the file is never left half-written, so resuming is "run what has no row". Write-ahead logging
lets `factory-sim report` read while a study writes. Only the study's own process writes: workers
return their outcomes and the main process stores them, one transaction each, so no two writers
ever meet. A lock file keeps a second study out of the same folder while one runs; only the
study's own process holds it (a forked worker lets go of it at once), so the folder is free the
moment the study ends, however it ends.
"""

from __future__ import annotations

import fcntl
import json
import os
import sqlite3
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from factory_sim.errors import FactorySimError
from factory_sim.registry import describe

from .spec import Study, repeat_seed
from .store_check import DamagedStore, check_store

STORE_NAME = "store.sqlite"
LOCK_NAME = ".study.lock"
SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS plan (key TEXT PRIMARY KEY, idx INTEGER NOT NULL,
                                 params TEXT NOT NULL, seed INTEGER NOT NULL,
                                 repeat INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS runs (key TEXT PRIMARY KEY,
                                 status TEXT NOT NULL CHECK (status IN ('ok', 'error')),
                                 metrics TEXT, error TEXT, wall_s REAL NOT NULL,
                                 finished_at TEXT NOT NULL);
"""


#: the lock files this process holds, which a forked child closes (`_release_in_child`)
_held_locks: set[int] = set()


def _release_in_child() -> None:
    """A forked child shares the parent's lock (flock belongs to the open file, which both
    then hold): closing the child's copy leaves the lock with the parent alone."""
    for fd in _held_locks:
        os.close(fd)
    _held_locks.clear()


os.register_at_fork(after_in_child=_release_in_child)


class StoreError(FactorySimError, ValueError):
    """A result folder that cannot be used: not a store, another study's, or busy."""


@dataclass(frozen=True)
class Row:
    """A planned run and, once it has run, its outcome (`status` None until then)."""

    key: str
    index: int
    params: dict[str, Any]
    seed: int
    repeat: int
    status: str | None
    metrics: dict[str, Any] | None
    error: str | None
    wall_s: float | None


class ResultStore:
    """Open (creating if need be) the store in `folder`."""

    def __init__(self, folder: str | Path, *, create: bool = True) -> None:
        self.folder = Path(folder)
        self.path = self.folder / STORE_NAME
        if self.folder.exists() and not self.folder.is_dir():
            raise StoreError(f"{self.folder}: is a file, not a folder for results")
        if self.path.exists() and not self.path.is_file():
            raise StoreError(f"{self.path}: not a result store (not a file)")
        if not create and not self.path.exists():
            raise StoreError(f"{self.folder}: no study results here (no {STORE_NAME})")
        if self.path.exists():   # checked before anything is written to it
            try:
                check_store(self.path, planned=not create)
            except DamagedStore as err:
                raise StoreError(f"{self.path}: {err}; nothing in it was changed") from None
        self.folder.mkdir(parents=True, exist_ok=True)
        self._lock = None
        self.db = _Connection(self.path)
        if create:
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=NORMAL")
            self.db.execute_script(f"BEGIN; {SCHEMA} COMMIT;")

    def close(self) -> None:
        self.db.close()
        if self._lock in _held_locks:   # not once a fork has closed it
            _held_locks.discard(self._lock)
            os.close(self._lock)
        self._lock = None

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def lock(self) -> None:
        """Hold the folder for this study; the lock dies with the process, however it ends.
        Held already, it stays held."""
        if self._lock in _held_locks:
            return
        fd = os.open(self.folder / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise StoreError(f"{self.folder}: another study is running here") from None
        self._lock = fd
        _held_locks.add(fd)

    def meta(self) -> dict[str, Any]:
        return {k: json.loads(v) for k, v in self.db.execute("SELECT name, value FROM meta")}

    def begin(self, study: Study) -> None:
        """Record the study's plan, replacing an earlier plan of the same kind of study.

        Runs of an earlier plan stay stored, so a study edited and run again reuses every run
        it still has; the report shows the current plan's runs.
        """
        self.check_kind(study)
        meta = {"kind": study.kind, "name": study.name, "description": study.description,
                "source": study.source, "seed": study.seed, "varied": list(study.varied),
                "sampled": list(study.sampled),
                "routes": {k: [list(p) for p in v] for k, v in study.routes.items()}}
        if study.runner is not None:
            meta["function"] = describe(study.runner)
        with self._transaction():
            self.db.execute("DELETE FROM plan")
            self.db.executemany("INSERT INTO plan VALUES (?, ?, ?, ?, ?)",
                                [(r.key, r.index, json.dumps(r.params), r.seed, r.repeat)
                                 for r in study.runs])
            self.db.executemany("INSERT OR REPLACE INTO meta VALUES (?, ?)",
                                [(k, json.dumps(v)) for k, v in meta.items()])

    def check_kind(self, study: Study) -> None:
        """Refuse a study of another kind than the one whose results the folder holds."""
        old = self.meta().get("kind")
        if old is not None and old != study.kind:
            raise StoreError(f"{self.folder}: holds the results of a {old} study; this is a "
                             f"{study.kind} study (choose another result folder)")

    def seed_change(self, study: Study) -> str | None:
        """What running `study` here does to the stored runs of the same study under another
        seed, when the current plan is of that seed: they stay stored, but `begin` replaces the
        plan, so the report shows `study`'s seed only. None when there are no such runs."""
        meta = self.meta()
        if meta.get("name") != study.name or meta.get("kind") != study.kind:
            return None
        old_seed = meta.get("seed")
        if old_seed is None:   # a store written before the seed was kept: its first repeat's
            firsts = {s for (s,) in self.db.execute("SELECT seed FROM plan WHERE repeat = 0")}
            if not firsts or repeat_seed(study.seed, 0) in firsts:
                return None
        elif old_seed == study.seed:
            return None
        stored = {k for (k,) in self.db.execute(
            "SELECT p.key FROM plan p JOIN runs r ON r.key = p.key")}
        kept = len(stored - set(study.keys))
        if not kept:
            return None
        seed = "another seed" if old_seed is None else f"seed {old_seed}"
        again = "" if old_seed is None else (f" (run with --seed {old_seed} again, which "
                                             "reruns nothing, to report them)")
        return (f"{self.folder}: the {kept} runs stored for {seed} are kept, but the report "
                f"will show the runs of seed {study.seed} only{again}")

    def finished_keys(self) -> set[str]:
        return {k for (k,) in self.db.execute("SELECT key FROM runs")}

    def record(self, key: str, status: str, payload: Any, wall_s: float) -> None:
        """Store one outcome; a run already stored keeps its first outcome."""
        metrics, error = (json.dumps(payload), None) if status == "ok" else (None, payload)
        now = datetime.now(UTC).isoformat(timespec="seconds")
        with self._transaction():
            self.db.execute("INSERT OR IGNORE INTO runs VALUES (?, ?, ?, ?, ?, ?)",
                            (key, status, metrics, error, wall_s, now))

    def forget_failures(self, keys: list[str]) -> None:
        """Delete the failed outcomes of `keys`, so that they run again; results stay. For a
        sweep from Python, whose failures are most often a bug fixed since in its function."""
        with self._transaction():
            self.db.executemany("DELETE FROM runs WHERE key = ? AND status = 'error'",
                                [(k,) for k in keys])

    def rows(self) -> list[Row]:
        """The current plan in order, each run with its outcome if it has one."""
        query = ("SELECT p.key, p.idx, p.params, p.seed, p.repeat, r.status, r.metrics, "
                 "r.error, r.wall_s FROM plan p LEFT JOIN runs r ON r.key = p.key ORDER BY p.idx")
        return [Row(key, idx, json.loads(params), seed, repeat, status,
                    None if metrics is None else json.loads(metrics), error, wall_s)
                for key, idx, params, seed, repeat, status, metrics, error, wall_s
                in self.db.execute(query)]

    def _transaction(self):
        return _Transaction(self.db)


class _Connection:
    """The store's SQLite connection, where any SQLite error (a disk that fills, damage that
    appears while a study runs) is a `StoreError` naming the file. Queries return their rows."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._db = self._call(sqlite3.connect, path, isolation_level=None)

    def _call(self, fn, *args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except sqlite3.DatabaseError as err:
            raise StoreError(f"{self.path}: not a sound result store ({err})") from None

    def execute(self, sql: str, args=()) -> list[tuple]:
        return self._call(lambda: self._db.execute(sql, args).fetchall())

    def executemany(self, sql: str, rows) -> None:
        self._call(self._db.executemany, sql, rows)

    def execute_script(self, sql: str) -> None:
        self._call(self._db.executescript, sql)

    def close(self) -> None:
        self._db.close()


class _Transaction:
    """BEGIN ... COMMIT, or ROLLBACK when the block raises."""

    def __init__(self, db: _Connection) -> None:
        self.db = db

    def __enter__(self) -> None:
        self.db.execute("BEGIN IMMEDIATE")

    def __exit__(self, kind, *rest) -> None:
        self.db.execute("COMMIT" if kind is None else "ROLLBACK")
