"""`sweep` from Python: the study's store, seeds and resume, for any callable."""

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import factory_sim as fs
from factory_sim.errors import FactorySimError
from factory_sim.study import RunsFailed, load_study, sweep
from factory_sim.study.runs import RUNNERS
from factory_sim.study.spec import repeat_seed

CALLS: list[dict] = []


def draw(x, scale=1.0, *, seed):
    """A run whose result depends on its parameters and seed, and that counts its calls."""
    CALLS.append({"x": x, "seed": seed})
    rng = np.random.default_rng(seed)
    return {"value": float(rng.normal(x, scale)), "big": bool(rng.random() < 0.5),
            "n": np.int64(x) * 2, "trace": [1, 2, 3]}


def fails_on_three(x, *, seed):
    CALLS.append({"x": x, "seed": seed})
    if x == 3 and not os.environ.get("SWEEP_FIXED"):
        raise ZeroDivisionError("x is three")
    return {"y": x * 10}


def shift_kpis(agvs, *, seed):
    r = fs.run_shift(agvs=agvs, hours=0.1, seed=seed)
    return {"delivered": r.delivered, "utilisation": float(np.mean(r.utilisation))}


@pytest.fixture(autouse=True)
def _no_calls():
    CALLS.clear()


@settings(max_examples=15, deadline=None)
@given(xs=st.lists(st.integers(-50, 50), min_size=1, max_size=4, unique=True),
       repeats=st.integers(1, 3), seed=st.integers(0, 2**63 - 1))
def test_a_second_sweep_on_the_same_store_recomputes_nothing(tmp_path_factory, xs, repeats,
                                                              seed):
    store = tmp_path_factory.mktemp("store")
    CALLS.clear()   # hypothesis runs every example in one call of the fixture
    first = sweep(draw, grid={"x": xs}, repeats=repeats, seed=seed, store=store)
    assert len(CALLS) == len(first) == len(xs) * repeats
    CALLS.clear()
    assert sweep(draw, grid={"x": xs}, repeats=repeats, seed=seed, store=store) == first
    assert CALLS == []
    # one more value runs its repeats only
    extra = max(xs) + 1
    grown = sweep(draw, grid={"x": [*xs, extra]}, repeats=repeats, seed=seed, store=store)
    assert [c["x"] for c in CALLS] == [extra] * repeats
    assert grown[:len(first)] == first


@settings(max_examples=10, deadline=None)
@given(xs=st.lists(st.integers(0, 9), min_size=1, max_size=3, unique=True),
       repeats=st.integers(1, 3), seed=st.integers(0, 2**63 - 1))
def test_rows_are_params_seed_and_scalar_fields_with_the_study_files_seeds(xs, repeats, seed):
    rows = sweep(draw, grid={"x": xs}, fixed={"scale": 0.5}, repeats=repeats, seed=seed)
    assert [(r["x"], r["seed"]) for r in rows] == \
        [(x, repeat_seed(seed, k)) for x in xs for k in range(repeats)]
    for row in rows:
        rng = np.random.default_rng(row["seed"])
        assert row["value"] == float(rng.normal(row["x"], 0.5)) and row["scale"] == 0.5
        assert type(row["n"]) is int and row["n"] == 2 * row["x"]
        assert "trace" not in row   # a list is not a table's cell


@pytest.mark.parametrize("seed", [0, 11, 2026])
def test_a_sweep_seeds_its_repeats_as_a_study_file_does(tmp_path, seed):
    path = tmp_path / "s.yaml"
    path.write_text(f"kind: shift\nseed: {seed}\nrepeats: 3\nfixed: {{hours: 0.1}}\n"
                    "grid: {agvs: [1, 2]}\n")
    study = load_study(path)
    rows = sweep(draw, grid={"x": [1, 2]}, repeats=3, seed=seed)
    assert [r["seed"] for r in rows] == [run.seed for run in study.runs]


def test_one_worker_and_two_give_the_same_rows(tmp_path):
    grid = {"agvs": [1, 2, 3]}
    here = sweep(shift_kpis, grid=grid, repeats=2, seed=5, workers=1, store=tmp_path / "a")
    pooled = sweep(shift_kpis, grid=grid, repeats=2, seed=5, workers=2, store=tmp_path / "b")
    assert pooled == here
    assert len({r["delivered"] for r in here}) > 1   # the rows differ: the runs ran


HELPER = textwrap.dedent("""
    import os, time

    def slow(x, *, seed):
        with open(os.environ["SWEEP_LOG"], "a") as log:
            log.write(f"{x}\\n")
        time.sleep(0.05)
        return {"y": x * x + seed % 1000}
""")


@pytest.mark.slow
def test_a_killed_sweep_resumes_running_only_what_was_not_stored(tmp_path, monkeypatch):
    (tmp_path / "sweep_helper.py").write_text(HELPER)
    monkeypatch.syspath_prepend(str(tmp_path))
    log = tmp_path / "calls.log"
    monkeypatch.setenv("SWEEP_LOG", str(log))
    store = tmp_path / "store"
    script = ("import sys; sys.path.insert(0, sys.argv[1]); import sweep_helper; "
              "from factory_sim.study import sweep; "
              "sweep(sweep_helper.slow, grid={'x': list(range(40))}, store=sys.argv[2])")
    proc = subprocess.Popen([sys.executable, "-c", script, str(tmp_path), str(store)])
    try:
        deadline = time.monotonic() + 60
        while _stored(store) < 5:
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    stored = _stored(store)
    assert 5 <= stored < 40
    import sweep_helper
    log.write_text("")
    rows = sweep(sweep_helper.slow, grid={"x": list(range(40))}, store=store)
    assert len(log.read_text().split()) == 40 - stored
    log.write_text("")
    assert rows == sweep(sweep_helper.slow, grid={"x": list(range(40))},
                         store=tmp_path / "fresh")


def _stored(store) -> int:
    if not (store / "store.sqlite").exists():
        return 0
    with sqlite3.connect(store / "store.sqlite") as db:
        try:
            return db.execute("SELECT count(*) FROM runs").fetchone()[0]
        except sqlite3.OperationalError:   # the tables are not made yet
            return 0


def test_failed_runs_are_reported_kept_apart_and_run_again_once_fixed(tmp_path, monkeypatch):
    store = tmp_path / "store"
    with pytest.raises(RunsFailed) as err:
        sweep(fails_on_three, grid={"x": [1, 2, 3, 4]}, repeats=2, store=store)
    message = str(err.value)
    assert "\n" not in message and message.startswith("2 of 8 runs failed")
    assert "x=3" in message and "ZeroDivisionError: x is three" in message
    assert [(r["x"], r["y"]) for r in err.value.rows] == \
        [(x, 10 * x) for x in (1, 2, 4) for _ in range(2)]
    CALLS.clear()
    monkeypatch.setenv("SWEEP_FIXED", "1")
    rows = sweep(fails_on_three, grid={"x": [1, 2, 3, 4]}, repeats=2, store=store)
    assert [c["x"] for c in CALLS] == [3, 3]
    assert [r["y"] for r in rows] == [10 * x for x in (1, 2, 3, 4) for _ in range(2)]


def test_a_registered_kind_is_swept_by_name_on_the_same_runs(tmp_path, monkeypatch):
    monkeypatch.setitem(RUNNERS._objects, "draw", draw)
    by_object = sweep(draw, grid={"x": [1, 2]}, store=tmp_path)
    CALLS.clear()
    assert sweep("draw", grid={"x": [1, 2]}, store=tmp_path) == by_object
    assert CALLS == []


def test_a_sweep_of_a_study_files_kind_stores_the_files_runs(tmp_path, capsys):
    from factory_sim.cli import main
    rows = sweep("shift", grid={"agvs": [1, 2]}, fixed={"hours": 0.1}, repeats=2, seed=9,
                 store=tmp_path / "out")
    assert [(r["agvs"], r["hours"]) for r in rows] == [(1, 0.1)] * 2 + [(2, 0.1)] * 2
    assert all(r["collisions"] == 0 and r["throughput_per_h"] >= 0 for r in rows)
    study = tmp_path / "shift.yaml"
    study.write_text("kind: shift\nseed: 9\nrepeats: 2\nfixed: {hours: 0.1}\n"
                     "grid: {agvs: [1, 2]}\n")
    assert main(["study", str(study), "-o", str(tmp_path / "out"), "--workers", "1",
                 "--json"]) == 0
    assert '"stored_before": 4, "ran": 0' in capsys.readouterr().out


def test_the_store_is_the_one_factory_sim_report_reads(tmp_path, capsys):
    from factory_sim.cli import main
    sweep(draw, grid={"x": [1, 2]}, repeats=3, store=tmp_path)
    assert main(["report", str(tmp_path), "--no-plots"]) == 0
    out = capsys.readouterr().out
    assert "6 of 6 runs stored" in out and "value" in out and "seed" not in out.split("\n")[1]
    study = tmp_path / "s.yaml"
    study.write_text("kind: shift\ngrid: {agvs: [1]}\nfixed: {hours: 0.1}\n")
    assert main(["study", str(study), "-o", str(tmp_path), "--workers", "1"]) == 2
    assert "holds the results of a test_sweep.draw study" in capsys.readouterr().err


def test_a_frame_needs_pandas(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(FactorySimError, match=r"^frame: .*pandas"):
        sweep(draw, grid={"x": [1]}, frame=True)


def test_a_frame_holds_the_rows():
    pandas = pytest.importorskip("pandas")
    frame = sweep(draw, grid={"x": [1, 2]}, repeats=2, frame=True)
    assert isinstance(frame, pandas.DataFrame)
    assert frame.to_dict("records") == sweep(draw, grid={"x": [1, 2]}, repeats=2)


def needs_y(x, y, *, seed):
    return {"z": x + y}


def no_seed(x):
    return {"z": x}


@pytest.mark.parametrize("kwargs, field", [
    ({"grid": {}}, "grid: empty"),
    ({"grid": [("x", [1])]}, "grid: expected a mapping"),
    ({"grid": {"x": [1], "speed": [2]}}, "grid.speed: test_sweep.draw takes no parameter"),
    ({"grid": {"xx": [1]}}, "grid.xx: test_sweep.draw takes no parameter 'xx' (did you mean 'x'?)"),
    ({"grid": {"x": []}}, "grid.x: an empty list"),
    ({"grid": {"x": "123"}}, "grid.x: expected a list of values"),
    ({"grid": {"x": 3}}, "grid.x: expected a list of values"),
    ({"grid": {"x": [1, 1]}}, "grid.x[1]: 1 is listed twice"),
    ({"grid": {"x": [object()]}}, "grid.x[0]: object"),
    ({"grid": {"x": [1], "seed": [1, 2]}}, "grid.seed: each run's seed"),
    ({"grid": {"x": [1]}, "fixed": {"x": 2}}, "grid.x: already set in fixed"),
    ({"grid": {"x": [1]}, "fixed": {"bogus": 2}}, "fixed.bogus: test_sweep.draw takes no"),
    ({"grid": {"x": [1]}, "repeats": 0}, "repeats: must be an integer of at least 1, got 0"),
    ({"grid": {"x": [1]}, "repeats": -3}, "repeats: must be an integer of at least 1"),
    ({"grid": {"x": [1]}, "repeats": 1.5}, "repeats: must be an integer"),
    ({"grid": {"x": [1]}, "repeats": True}, "repeats: must be an integer"),
    ({"grid": {"x": [1]}, "seed": -1}, "seed: must be an integer from 0 to"),
    ({"grid": {"x": [1]}, "seed": 2**63}, "seed: must be an integer from 0 to"),
    ({"grid": {"x": [1]}, "workers": 0}, "workers: must be an integer from 1 to 1024"),
    ({"grid": {"x": list(range(1000))}, "repeats": 300}, "grid: 300,000 runs"),
    ({"grid": {"x": range(10**9)}}, "grid.x: more than the 250,000 values"),
])
def test_bad_input_is_one_line_naming_the_field_and_stores_nothing(tmp_path, kwargs, field):
    with pytest.raises(FactorySimError) as err:
        sweep(draw, store=tmp_path / "store", **kwargs)
    assert str(err.value).startswith(field) and "\n" not in str(err.value)
    assert not (tmp_path / "store").exists() and CALLS == []


@pytest.mark.parametrize("fn, grid, field", [
    (needs_y, {"x": [1]}, "fn: test_sweep.needs_y needs 'y', which neither grid nor fixed"),
    (no_seed, {"x": [1]}, "fn: test_sweep.no_seed takes no keyword 'seed'"),
    (lambda x, *, seed: {}, {"x": [1]}, "fn: test_sweep.<lambda> has no name"),
    (42, {"x": [1]}, "fn: expected a callable"),
    ("drwa", {"x": [1]}, "fn: unknown kind of run 'drwa'"),
    ("round", {"agvs": [0]}, "<dict>: grid.agvs[0]: must be >= 1 AGVs, got 0 AGVs"),
    ("shift", {"agvz": [1]}, "<dict>: grid.agvz: unknown parameter 'agvz' for a shift run (did"),
])
def test_a_function_that_cannot_run_the_grid_is_refused(tmp_path, fn, grid, field):
    with pytest.raises(FactorySimError) as err:
        sweep(fn, grid=grid, store=tmp_path / "store")
    assert str(err.value).startswith(field) and "\n" not in str(err.value)
    assert not (tmp_path / "store").exists()


def test_a_function_workers_cannot_import_is_refused_before_running():
    def local(x, *, seed):
        return {"x": x}
    local.__qualname__ = "local"   # named as if at top level, but not importable
    with pytest.raises(FactorySimError, match=r"^fn: .*cannot be sent to worker processes"):
        sweep(local, grid={"x": [1]}, workers=2)
