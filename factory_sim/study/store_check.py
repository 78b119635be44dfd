"""Checking a result store before it is used: a damaged or foreign file is refused in one line.

A store can be damaged without SQLite noticing on open (a disk error, a copy cut short, another
program writing into it): read as it is, it gave tracebacks, or worse a study that reported
success over runs it could no longer see. So a store is checked, read-only, before anything is
written to it or reported from it: SQLite's own check of every page, the tables and columns a
store has, the study it holds, and every stored value that is JSON. Nothing is changed in a
store that fails: its runs may still be recoverable by hand.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

from factory_sim.errors import FactorySimError

from .params import PARAMS

SQLITE_MAGIC = b"SQLite format 3\0"
#: the columns of each table of a result store, in order
TABLES = {"meta": ["name", "value"],
          "plan": ["key", "idx", "params", "seed", "repeat"],
          "runs": ["key", "status", "metrics", "error", "wall_s", "finished_at"]}
#: what the plan's metadata must say for a report to be made of it
REQUIRED_META = {"kind": str, "name": str, "varied": list}
#: what a run's metric may be: a number, a yes/no, a label (a round's boxes) or nothing
METRIC_TYPES = (int, float, str, type(None))
#: the metadata written by later versions, checked when present; `function` names what a sweep
#: from Python ran, whose kind is then its own name rather than one of the study file's
OPTIONAL_META = {"description": str, "source": str, "seed": int, "sampled": list, "routes": dict,
                 "function": str}


class DamagedStore(FactorySimError, ValueError):
    """What is wrong with a store, in words; the caller names the file."""


def check_store(path: Path, *, planned: bool) -> None:
    """Raise `DamagedStore` unless the SQLite file at `path` is a sound result store.

    A store stopped while it was being created (some tables missing, none holding anything)
    is sound; with `planned`, as for a report, it must hold a study's plan."""
    _check_size(path)
    try:
        db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    except sqlite3.Error as err:
        raise DamagedStore(f"cannot be opened ({err})") from None
    try:
        _check(db, planned)
    except sqlite3.DatabaseError as err:   # damage the checks themselves ran into
        what = "not a result store" if err.sqlite_errorname == "SQLITE_NOTADB" else "damaged"
        raise DamagedStore(f"{what} ({err})") from None
    finally:
        db.close()


def _check_size(path: Path) -> None:
    """A file cut short (a copy or a disk that stopped) is refused even where SQLite would
    read it: SQLite pads a short last page with zeros."""
    size = path.stat().st_size
    with path.open("rb") as file:
        header = file.read(100)
    if not size:
        return   # an empty database, as SQLite creates it
    if len(header) < 100 or not header.startswith(SQLITE_MAGIC):
        raise DamagedStore("not a result store (not an SQLite file)")
    page = int.from_bytes(header[16:18], "big")
    page = 65536 if page == 1 else page
    pages = int.from_bytes(header[28:32], "big")
    # The header's page count, when up to date; not while a write-ahead log holds pages that
    # a checkpoint, perhaps stopped half-way, copies into the file (the log is then read first)
    wal = path.with_name(path.name + "-wal")
    counted = header[92:96] == header[24:28] and not (wal.exists() and wal.stat().st_size)
    if size % page or (counted and pages * page > size):
        raise DamagedStore(f"damaged: cut short ({size} bytes, not the "
                           f"{max(pages, size // page + 1)} pages of {page} bytes it has)")


def _check(db: sqlite3.Connection, planned: bool) -> None:
    problems = [" ".join(p.replace("*** in database main ***", "").split())
                for (p,) in db.execute("PRAGMA quick_check")]
    if problems != ["ok"]:
        raise DamagedStore(f"damaged: SQLite's check finds {problems[0]}"
                           + (f" and {len(problems) - 1} more problems" if len(problems) > 1
                              else ""))
    tables = {name for (name,) in db.execute(
        "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'")}
    foreign = sorted(tables - set(TABLES))
    if foreign:
        raise DamagedStore(f"not a result store: it has the table(s) {', '.join(foreign)} "
                           f"(a result store has {', '.join(TABLES)})")
    for table in sorted(tables):
        columns = [row[1] for row in db.execute(f"PRAGMA table_info({table})")]
        if columns != TABLES[table]:
            raise DamagedStore(f"not a result store: table {table} has the columns "
                               f"{', '.join(columns)}, not {', '.join(TABLES[table])}")
    holds = {t: db.execute(f"SELECT 1 FROM {t} LIMIT 1").fetchone() is not None for t in tables}
    if not any(holds.values()):   # stopped while being created, or never planned
        if planned:
            raise DamagedStore("holds no study yet (it was stopped before its plan was stored)")
        return
    missing = sorted(set(TABLES) - tables)
    if missing:
        raise DamagedStore(f"damaged: the table(s) {', '.join(missing)} are missing")
    meta = _meta(db)
    _check_plan(db, meta["varied"])
    _check_runs(db)


def _meta(db: sqlite3.Connection) -> dict:
    meta = {}
    for name, value in db.execute("SELECT name, value FROM meta"):
        try:
            meta[name] = json.loads(value)
        except (TypeError, ValueError):
            raise DamagedStore(f"damaged: the study's {name!r} is not JSON: {value!r:.60}") \
                from None
    for name in REQUIRED_META:
        if name not in meta:
            raise DamagedStore(f"damaged: the study's {name!r} is missing")
    for name, kind in {**REQUIRED_META, **OPTIONAL_META}.items():
        if name in meta and not isinstance(meta[name], kind):
            raise DamagedStore(f"damaged: the study's {name!r} is not a {kind.__name__}: "
                               f"{meta[name]!r:.60}")
    if meta["kind"] not in PARAMS and not (meta["kind"] and "function" in meta):
        raise DamagedStore(f"damaged: the study's kind {meta['kind']!r:.30} is not a kind of run")
    if not all(isinstance(v, str) for v in meta["varied"]):
        raise DamagedStore(f"damaged: the study's 'varied' is not a list of names: "
                           f"{meta['varied']!r:.60}")
    return meta


def _objects(db: sqlite3.Connection, query: str):
    """(key, value) of each row of `query` whose second column is JSON, parsed as the store
    wrote it (Python's JSON, which SQLite's own JSON functions do not all read); the value is
    None where the text is not a JSON object."""
    for key, text in db.execute(query):
        try:
            value = json.loads(text)
        except (TypeError, ValueError):
            value = None
        yield key, value if isinstance(value, dict) else None


def _check_plan(db: sqlite3.Connection, varied: list[str]) -> None:
    bad = _first(db, "SELECT key FROM plan WHERE typeof(idx) != 'integer' OR "
                 "typeof(seed) != 'integer' OR typeof(repeat) != 'integer'")
    if bad is not None:
        raise DamagedStore(f"damaged: planned run {bad} has a place, seed or repeat that is not "
                           "an integer")
    for key, params in _objects(db, "SELECT key, params FROM plan"):
        if params is None:
            raise DamagedStore(f"damaged: the parameters of planned run {key} are not a JSON "
                               "object")
        missing = [name for name in varied if name not in params]
        if missing:
            raise DamagedStore(f"damaged: planned run {key} has no value of {missing[0]!r}, "
                               "which the study varies")


def _check_runs(db: sqlite3.Connection) -> None:
    bad = _first(db, "SELECT key FROM runs WHERE typeof(wall_s) NOT IN ('real', 'integer') OR "
                 "(status = 'error' AND typeof(error) != 'text')")
    if bad is not None:
        raise DamagedStore(f"damaged: run {bad} has no wall time or, failed, no error message")
    for key, metrics in _objects(db, "SELECT key, metrics FROM runs WHERE status = 'ok'"):
        if metrics is None:
            raise DamagedStore(f"damaged: the metrics of run {key} are not a JSON object")
        odd = [k for k, v in metrics.items() if not isinstance(v, METRIC_TYPES)]
        if odd:
            raise DamagedStore(f"damaged: the metric {odd[0]!r} of run {key} is not a number, "
                               "a yes/no, a label or empty")


def _first(db: sqlite3.Connection, query: str) -> str | None:
    row = db.execute(query + " LIMIT 1").fetchone()
    return None if row is None else row[0]
