"""Damaged or foreign result stores: `study` (resuming) and `report` refuse each in one line
naming the file, exit 2, never report success, and leave the file as it was."""

from __future__ import annotations

import random
import shutil
import sqlite3
from pathlib import Path

import pytest

from factory_sim.cli import main
from factory_sim.study import ResultStore, load_study, run_study

STUDY = """\
kind: round
seed: 4
repeats: 3
fixed: {round: 1}
grid:
  agvs: [1, 2]
  start: [sw, ne]
"""


@pytest.fixture(scope="module")
def sound(tmp_path_factory) -> tuple[Path, Path]:
    """A study file and the folder of its finished, compacted store: no free page, so every
    page of the file holds something the store needs."""
    base = tmp_path_factory.mktemp("sound")
    study_file = base / "study.yaml"
    study_file.write_text(STUDY)
    with ResultStore(base / "out") as store:
        run_study(load_study(study_file), store, workers=1)
    db = sqlite3.connect(base / "out" / "store.sqlite")
    db.execute("VACUUM")
    db.execute("PRAGMA journal_mode=DELETE")
    assert db.execute("PRAGMA freelist_count").fetchone() == (0,)
    db.close()
    return study_file, base / "out"


def sql(*statements: str):
    def damage(path: Path) -> None:
        db = sqlite3.connect(path)
        for statement in statements:
            db.execute(statement)
        db.commit()
        db.close()
    return damage


def random_page(which: str, seed: int):
    def damage(path: Path) -> None:
        data = bytearray(path.read_bytes())
        page = int.from_bytes(data[16:18], "big")
        pages = len(data) // page
        n = pages - 1 if which == "last" else pages // 2
        data[n * page:(n + 1) * page] = random.Random(seed).randbytes(page)
        path.write_bytes(bytes(data))
    return damage


def truncate(share: float):
    def damage(path: Path) -> None:
        data = path.read_bytes()
        path.write_bytes(data[:int(len(data) * share)])
    return damage


def zeroed(path: Path) -> None:
    path.write_bytes(bytes(path.stat().st_size))


def not_sqlite(path: Path) -> None:
    path.write_text("kind: round\nthis is a study file, not a store\n" * 50)


def a_directory(path: Path) -> None:
    path.unlink()
    path.mkdir()
    (path / "inside.txt").write_text("x")


def foreign_database(path: Path) -> None:
    path.unlink()
    sql("CREATE TABLE users (id INTEGER PRIMARY KEY, name TEXT)",
        "INSERT INTO users VALUES (1, 'ada')")(path)


DAMAGES = {
    "truncated to half": truncate(0.5),
    "truncated by a byte": truncate(0.999),
    "zeroed": zeroed,
    **{f"random last page {s}": random_page("last", s) for s in range(3)},
    **{f"random middle page {s}": random_page("middle", s) for s in range(3)},
    "not sqlite": not_sqlite,
    "a directory": a_directory,
    "a foreign database": foreign_database,
    "an extra table": sql("CREATE TABLE notes (text TEXT)"),
    "runs of another schema": sql("ALTER TABLE runs RENAME TO old_runs",
                                  "CREATE TABLE runs (key TEXT, score REAL)",
                                  "DROP TABLE old_runs"),
    "dropped runs": sql("DROP TABLE runs"),
    "dropped plan": sql("DROP TABLE plan"),
    "non-JSON metrics": sql("UPDATE runs SET metrics = '{\"score\": 1' WHERE rowid = 2"),
    "metrics a list": sql("UPDATE runs SET metrics = '[1, 2]' WHERE rowid = 1"),
    "ok run without metrics": sql("UPDATE runs SET metrics = NULL WHERE rowid = 3"),
    "a metric that is a list": sql("UPDATE runs SET metrics = '{\"score\": [1]}' "
                                   "WHERE rowid = 4"),
    "wall time text": sql("UPDATE runs SET wall_s = 'slow' WHERE rowid = 5"),
    "seed text": sql("UPDATE plan SET seed = 'abc' WHERE rowid = 3"),
    "failed run without message": sql("UPDATE runs SET status = 'error', metrics = NULL "
                                      "WHERE rowid = 6"),
    "non-JSON parameters": sql("UPDATE plan SET params = 'agvs=1' WHERE rowid = 1"),
    "a varied value missing": sql("UPDATE plan SET params = '{}' WHERE rowid = 2"),
    "missing meta kind": sql("DELETE FROM meta WHERE name = 'kind'"),
    "missing meta varied": sql("DELETE FROM meta WHERE name = 'varied'"),
    "non-JSON meta": sql("UPDATE meta SET value = 'shift' WHERE name = 'kind'"),
    "an unknown kind": sql("UPDATE meta SET value = '\"banana\"' WHERE name = 'kind'"),
    "meta of the wrong type": sql("UPDATE meta SET value = '\"agvs\"' WHERE name = 'varied'"),
    "empty meta": sql("DELETE FROM meta"),
}


def snapshot(path: Path):
    if path.is_dir():
        return sorted(p.name for p in path.iterdir())
    return path.read_bytes()


def damaged_copy(sound, tmp_path: Path, name: str) -> tuple[Path, Path, Path]:
    study_file, folder = sound
    out = tmp_path / "out"
    shutil.copytree(folder, out)
    DAMAGES[name](out / "store.sqlite")
    return study_file, out, out / "store.sqlite"


def assert_refused(code: int, err: str, store: Path) -> None:
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"factory-sim: error: {store}: ")


@pytest.mark.parametrize("name", DAMAGES)
def test_report_refuses_a_damaged_store_in_one_line(sound, tmp_path, capsys, name):
    _, out, store = damaged_copy(sound, tmp_path, name)
    before = snapshot(store)
    code = main(["report", str(out), "--no-plots"])
    captured = capsys.readouterr()
    assert_refused(code, captured.err, store)
    assert "runs stored" not in captured.out
    assert snapshot(store) == before


@pytest.mark.parametrize("name", DAMAGES)
def test_resuming_into_a_damaged_store_is_refused_and_changes_nothing(sound, tmp_path, capsys,
                                                                      name):
    study_file, out, store = damaged_copy(sound, tmp_path, name)
    before = snapshot(store)
    code = main(["study", str(study_file), "-o", str(out), "--workers", "1"])
    captured = capsys.readouterr()
    assert_refused(code, captured.err, store)
    assert "results in" not in captured.out
    assert snapshot(store) == before
    assert main(["study", str(study_file), "-o", str(out), "--dry-run"]) == 2


def test_a_sound_store_resumes_and_reports(sound, tmp_path, capsys):
    study_file, out, _ = damaged_copy(sound, tmp_path, "truncated to half")
    shutil.rmtree(out)
    shutil.copytree(sound[1], out)
    assert main(["study", str(study_file), "-o", str(out), "--workers", "1"]) == 0
    assert "12 runs, 12 were stored, ran 0" in capsys.readouterr().out
    assert main(["report", str(out), "--no-plots"]) == 0
    assert "12 of 12 runs stored" in capsys.readouterr().out


@pytest.mark.parametrize("stopped_at", ["an empty file", "meta table only", "every table"])
def test_a_store_stopped_while_created_is_resumed_but_not_reported(sound, tmp_path, capsys,
                                                                   stopped_at):
    """What a study killed while creating its store leaves: nothing to lose, nothing to
    report."""
    study_file, _ = sound
    out = tmp_path / "out"
    out.mkdir()
    store = out / "store.sqlite"
    store.touch()
    if stopped_at == "meta table only":
        sql("CREATE TABLE meta (name TEXT PRIMARY KEY, value TEXT NOT NULL)")(store)
    elif stopped_at == "every table":
        with ResultStore(out):
            pass
    assert main(["report", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{store}: holds no study yet" in err
    assert main(["study", str(study_file), "-o", str(out), "--workers", "1"]) == 0
    assert "12 runs, 0 were stored, ran 12" in capsys.readouterr().out
