"""Studies refuse what cannot run before anything runs or is created: leaks off the floor or
inside an obstacle, a dry run into another kind's folder, a missing Dask; and a seed changed
over a folder's stored runs is said, not silent."""

from __future__ import annotations

import json
import sqlite3
import sys
from pathlib import Path

import pytest

from factory_sim.cli import main
from factory_sim.config import ConfigError
from factory_sim.config.shipped import load_scenario, shipped_path
from factory_sim.study import load_study

STUDIES = Path(__file__).resolve().parents[1] / "studies"


def write(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def refused(tmp_path: Path, path: Path, capsys, *extra: str) -> str:
    """Run `factory-sim study` expecting a one-line refusal that creates nothing."""
    out = tmp_path / "out"
    assert main(["study", str(path), "-o", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert not out.exists(), sorted(out.iterdir())
    return err


ROUNDS = "kind: round\nseed: 1\nfixed: {round: 1}\ngrid: {agvs: [1, 2]}\n"
SHIFTS = "kind: shift\nseed: 1\nfixed: {hours: 0.1}\ngrid: {agvs: [1, 2]}\n"


# --- 1. leaks are checked against the scenario each run uses -------------------------------

def test_the_shipped_leak_study_with_a_leak_inside_a_press_is_refused_before_any_run(
        tmp_path, capsys):
    text = (STUDIES / "leak_coverage.yaml").read_text()
    assert text.count("[7.0, 3.6]") == 1
    path = write(tmp_path, text.replace("[7.0, 3.6]", "[3.0, 3.5]"), "leak_coverage.yaml")
    line = next(i for i, s in enumerate(path.read_text().splitlines(), 1) if "[3.0, 3.5]" in s)
    err = refused(tmp_path, path, capsys)
    assert f"{path}:{line}: grid.leak[12]: leak (3.00, 3.50) is inside obstacle 'press_1'" in err
    err = refused(tmp_path, path, capsys, "--dry-run")   # a dry run checks as much
    assert "inside obstacle 'press_1'" in err


def test_a_layout_without_a_leak_of_its_own_needs_one_set(tmp_path):
    scenario = shipped_path("layouts", "patrol_factory.yaml").read_text()
    lines = [s for s in scenario.splitlines() if not s.startswith("leak:")]
    (tmp_path / "no_leak.yaml").write_text("\n".join(lines) + "\n")
    path = write(tmp_path, "kind: patrol\nfixed: {layout: no_leak.yaml}\n")
    with pytest.raises(ConfigError, match=r":2: fixed.layout: .*no leak of its own: set leak"):
        load_study(path)
    write(tmp_path, "kind: patrol\nfixed: {layout: no_leak.yaml, leak: [1.5, 1.2]}\n")
    assert len(load_study(path).runs) == 1


def test_free_floor_leaks_and_good_leaks_pass_the_check(tmp_path):
    text = "kind: patrol\nseed: 5\nsamples: {count: 40, leak: free_floor}\n"
    study = load_study(write(tmp_path, text))
    scenario, _ = load_scenario("patrol_factory.yaml")
    assert len(study.runs) == 40
    for run in study.runs:
        assert not any(ob.contains(run.params["leak"]) for ob in scenario.obstacles)
    for path in sorted(STUDIES.glob("*.yaml")):
        assert load_study(path).runs, path.name


# --- 2. rules: 2019 unquoted ---------------------------------------------------------------

def test_unquoted_rules_years_are_the_rules_of_that_year(tmp_path):
    quoted = load_study(write(tmp_path, "kind: round\nfixed: {rules: '2022'}\n", "q.yaml"))
    bare = load_study(write(tmp_path, "kind: round\nfixed: {rules: 2022}\n", "b.yaml"))
    assert bare.runs[0].params["rules"] == "2022" and bare.keys == quoted.keys
    grid = load_study(write(tmp_path, "kind: round\ngrid: {rules: [2019, 2022]}\n", "g.yaml"))
    assert [r.params["rules"] for r in grid.runs] == ["2019", "2022"]
    with pytest.raises(ConfigError, match=r":2: fixed\.rules: 2020 is not one of '2019', '2022'"):
        load_study(write(tmp_path, "kind: round\nfixed: {rules: 2020}\n", "x.yaml"))
    with pytest.raises(ConfigError, match=r"fixed\.round: expected an integer"):
        load_study(write(tmp_path, "kind: round\nfixed: {round: '2'}\n", "y.yaml"))


# --- 3. a dry run refuses another kind's folder as the study does --------------------------

def test_a_dry_run_refuses_a_folder_of_another_kind_of_study(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["study", str(write(tmp_path, ROUNDS, "r.yaml")), "-o", str(out)]) == 0
    capsys.readouterr()
    before = (out / "store.sqlite").read_bytes()
    shifts = str(write(tmp_path, SHIFTS, "s.yaml"))
    for extra in (["--dry-run"], []):
        assert main(["study", shifts, "-o", str(out), *extra]) == 2
        captured = capsys.readouterr()
        assert captured.out == ""
        assert captured.err.count("\n") == 1 and "holds the results of a round study" in \
            captured.err
    assert (out / "store.sqlite").read_bytes() == before
    assert main(["study", str(tmp_path / "r.yaml"), "-o", str(out), "--dry-run"]) == 0
    assert "2 round runs, 2 already stored" in capsys.readouterr().out


def plan_seeds(out: Path) -> set[int]:
    db = sqlite3.connect(out / "store.sqlite")
    try:
        return {s for (s,) in db.execute("SELECT seed FROM plan")}
    finally:
        db.close()


# --- 4. a missing Dask creates nothing -----------------------------------------------------

@pytest.mark.parametrize("address", ["local", "tcp://127.0.0.1:9"])
def test_dask_without_the_extra_is_one_line_and_creates_nothing(tmp_path, capsys, monkeypatch,
                                                                address):
    monkeypatch.setitem(sys.modules, "distributed", None)   # `import distributed` now fails
    path = write(tmp_path, SHIFTS)
    err = refused(tmp_path, path, capsys, "--dask", address)
    assert "--dask: needs the dask extra" in err


def test_dask_without_the_extra_leaves_a_folders_results_as_they_were(tmp_path, capsys,
                                                                       monkeypatch):
    path = write(tmp_path, SHIFTS)
    out = tmp_path / "out"
    assert main(["study", str(path), "-o", str(out)]) == 0
    names, seeds = sorted(p.name for p in out.iterdir()), plan_seeds(out)
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert main(["study", str(path), "-o", str(out), "--dask", "local", "--seed", "2"]) == 2
    assert "dask extra" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == names
    assert plan_seeds(out) == seeds            # the plan is not replaced by one that never ran


def test_an_unreachable_scheduler_leaves_a_folders_plan_as_it_was(tmp_path, capsys,
                                                                   monkeypatch):
    distributed = pytest.importorskip("distributed")
    path = write(tmp_path, SHIFTS)
    out = tmp_path / "out"
    assert main(["study", str(path), "-o", str(out)]) == 0
    capsys.readouterr()
    seeds = plan_seeds(out)

    def refuse(*args, **kwargs):
        raise OSError("connection refused")

    monkeypatch.setattr(distributed, "Client", refuse)
    assert main(["study", str(path), "-o", str(out), "--dask", "tcp://127.0.0.1:9",
                 "--seed", "2"]) == 2
    err = capsys.readouterr().err   # the error alone: the seed's note is for a study started
    assert err.count("\n") == 1 and "cannot reach the scheduler" in err
    assert plan_seeds(out) == seeds


@pytest.mark.parametrize("existing", [False, True])
def test_an_unreachable_scheduler_leaves_no_folder_or_store_behind(tmp_path, capsys,
                                                                    monkeypatch, existing):
    """Into folders the study makes, none is left; into an empty folder of the user's, the
    folder stays and stays empty."""
    distributed = pytest.importorskip("distributed")
    path = write(tmp_path, SHIFTS)
    top = tmp_path / "new"
    out = top / "deeper" / "out"
    if existing:
        out.mkdir(parents=True)

    def refuse(*args, **kwargs):
        raise OSError("connection refused")

    monkeypatch.setattr(distributed, "Client", refuse)
    assert main(["study", str(path), "-o", str(out), "--dask", "tcp://127.0.0.1:9"]) == 2
    assert "cannot reach the scheduler" in capsys.readouterr().err
    if existing:
        assert out.is_dir() and list(out.iterdir()) == []
    else:
        assert not top.exists()


# --- 5. another seed into a folder says what happens to the earlier seed's runs ------------

def test_another_seed_into_a_folder_says_the_earlier_runs_are_kept_but_not_reported(
        tmp_path, capsys):
    path = write(tmp_path, ROUNDS.replace("seed: 1", "seed: 7"))
    out = str(tmp_path / "out")
    assert main(["study", str(path), "-o", out]) == 0
    assert "note" not in capsys.readouterr().err
    seed7 = plan_seeds(tmp_path / "out")
    assert main(["study", str(path), "-o", out, "--seed", "8", "--json", "--quiet"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["ran"] == 2
    note = captured.err.strip()
    assert "\n" not in note and note.startswith("factory-sim: note: ")
    assert "2 runs stored for seed 7 are kept" in note and "seed 8 only" in note
    assert "--seed 7" in note
    assert not plan_seeds(tmp_path / "out") & seed7      # the report now shows seed 8's plan
    # what the note promises: seed 7 again reruns nothing, and is what the report shows
    assert main(["study", str(path), "-o", out, "--seed", "7", "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["ran"] == 0 and "2 runs stored for seed 8" in captured.err
    assert plan_seeds(tmp_path / "out") == seed7
    assert main(["study", str(path), "-o", out, "--seed", "7"]) == 0   # the same seed: silent
    assert "note" not in capsys.readouterr().err


def test_a_store_without_its_seed_recorded_still_gets_the_note(tmp_path, capsys):
    path = write(tmp_path, ROUNDS)
    out = tmp_path / "out"
    assert main(["study", str(path), "-o", str(out)]) == 0
    db = sqlite3.connect(out / "store.sqlite")
    db.execute("DELETE FROM meta WHERE name = 'seed'")   # as stores written before it was kept
    db.commit()
    db.close()
    capsys.readouterr()
    assert main(["study", str(path), "-o", str(out), "--seed", "3"]) == 0
    assert "2 runs stored for another seed are kept" in capsys.readouterr().err
