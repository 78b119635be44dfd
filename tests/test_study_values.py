"""Every value of a study is checked before its first run: a file no run can read, a value the
run's floor refuses, a number out of bounds, an empty folder name or a Dask address naming no
scheduler is one line naming the study file, its line and field, and nothing is created."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from factory_sim.cli import main
from factory_sim.config import ConfigError
from factory_sim.limits import MAX_STUDY_RUNS
from factory_sim.study import load_study


def write(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def refused(tmp_path: Path, capsys, text: str, *options: str) -> str:
    """Run `study` on `text` and return its one line of error, checking nothing was made."""
    out = tmp_path / "out"
    code = main(["study", str(write(tmp_path, text)), "-o", str(out), "--workers", "1",
                 *options])
    captured = capsys.readouterr()
    assert code == 2, captured
    assert captured.out == "" and captured.err.count("\n") == 1
    assert not out.exists()
    return captured.err.removeprefix("factory-sim: error: ").strip()


NOT_A_LAYOUT = "name: not a layout\n"


@pytest.mark.parametrize("text, line, field, problem", [
    ("kind: round\nfixed: {layout: /etc/passwd}\n", 2, "fixed.layout",
     "top level must be a mapping"),
    ("kind: round\ngrid:\n  layout: [robot_at_factory_lite.yaml, bad.yaml]\n", 3,
     "grid.layout[1]", "bad.yaml:1: "),
    ("kind: round\nfixed: {robot: thesis_amr.yaml}\n", 2, "fixed.robot",
     "needs a line-following AGV file"),
    ("kind: round\ngrid:\n  robot: [raf_lite_agv.yaml, /etc/passwd]\n", 3, "grid.robot[1]",
     "top level must be a mapping"),
    ("kind: shift\nfixed: {hours: 0.1, layout: /etc/passwd}\n", 2, "fixed.layout",
     "top level must be a mapping"),
    ("kind: shift\nfixed: {hours: 0.1}\ngrid:\n  start: [sw, middle]\n", 4, "grid.start[1]",
     "'middle' is not a start area"),
    ("kind: shift\nfixed: {hours: 0.1, robot: bad.yaml}\n", 2, "fixed.robot", "bad.yaml:1: "),
    ("kind: patrol\nfixed: {robot: raf_lite_agv.yaml}\n", 2, "fixed.robot",
     "needs an AMR"),
    ("kind: patrol\nfixed: {layout: /etc/passwd}\n", 2, "fixed.layout",
     "top level must be a mapping"),
    ("kind: patrol\nroutes: {r: [[1.2, 1.2], [500.0, 1.2]]}\nfixed: {leak: [7.0, 1.2]}\n"
     "grid:\n  route: [r]\n", 2, "routes.r",
     "route point 2 (500.00, 1.20) is off the floor [0.00, 20.00] x [0.00, 12.00] of "
     "patrol_factory.yaml"),
])
def test_a_run_that_could_not_start_refuses_the_study_before_any_run(tmp_path, capsys, text,
                                                                     line, field, problem):
    write(tmp_path, NOT_A_LAYOUT, "bad.yaml")
    err = refused(tmp_path, capsys, text)
    assert err.startswith(f"{tmp_path / 'study.yaml'}:{line}: {field}: ")
    assert problem in err


def test_the_good_runs_of_those_studies_still_run(tmp_path, capsys):
    text = "kind: shift\nfixed: {hours: 0.1}\ngrid:\n  start: [sw, ne]\n"
    assert main(["study", str(write(tmp_path, text)), "-o", str(tmp_path / "out"),
                 "--workers", "1"]) == 0
    assert "2 runs, 0 were stored, ran 2;" in capsys.readouterr().out


@pytest.mark.parametrize("options, problem", [
    (["-o", ""], "argument -o/--output: an empty folder name"),
    (["-o", "  "], "argument -o/--output: an empty folder name"),
    (["--dask", "nonsense://x"], "--dask: 'nonsense://x' is not a scheduler address"),
    (["--dask", "tcp://host"], "--dask: 'tcp://host' is not a scheduler address"),
    (["--dask", "tcp://host:99999"], "port 99999 is not from 1 to 65535"),
    (["--seed", str(2**63)], "argument --seed: must be <= 9223372036854775807"),
])
def test_bad_options_are_one_line_and_create_nothing(tmp_path, capsys, monkeypatch, options,
                                                     problem):
    pytest.importorskip("distributed")
    monkeypatch.chdir(tmp_path)
    study = write(tmp_path, "kind: round\n")
    code = main(["study", str(study), *(["-o", "out"] if "-o" not in options else []),
                 *options])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and problem in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study.yaml"]
    assert main(["report", ""]) == 2
    assert "argument DIR: an empty folder name" in capsys.readouterr().err


# --- every number of a study file -----------------------------------------------------------

HOSTILE = [0, 1, -1, 2, 10**400, -(10**400), 2**63, 2**64 + 1, 1e-320, 1e-300, 0.5, 1e300,
           1e308, -1e308, math.inf, -math.inf, math.nan, MAX_STUDY_RUNS, MAX_STUDY_RUNS + 1]
numbers = st.one_of(st.sampled_from(HOSTILE), st.integers(-1000, 1000),
                    st.floats(allow_nan=True, allow_infinity=True))


def yaml_number(x: float | int) -> str:
    """`x` written as YAML reads it back as a number: a float with a dot and a signed
    exponent, an integer in digits."""
    if isinstance(x, int):
        return str(x)
    if math.isnan(x):
        return ".nan"
    if math.isinf(x):
        return ".inf" if x > 0 else "-.inf"
    return f"{x:.17e}"


#: study files with one number left open, and the field whose line names it
TEMPLATES = {
    "repeats": ("kind: round\nrepeats: {x}\ngrid: {{agvs: [1, 2]}}\n", ":2: repeats"),
    "seed": ("kind: round\nseed: {x}\n", ":2: seed"),
    "range from": ("kind: round\ngrid:\n  agvs: {{from: {x}, to: 3}}\n", ":3: grid.agvs"),
    "range to": ("kind: round\ngrid:\n  agvs: {{from: 1, to: {x}}}\n", ":3: grid.agvs"),
    "range step": ("kind: shift\nfixed: {{agvs: 2}}\ngrid:\n  hours: {{from: 0.1, to: 0.5, "
                   "step: {x}}}\n", ":4: grid.hours"),
    "sample count": ("kind: patrol\nsamples:\n  count: {x}\n  threshold: {{uniform: [20, 40]}}\n",
                     ":3: samples.count"),
    "uniform low": ("kind: patrol\nsamples:\n  count: 3\n  threshold: {{uniform: [{x}, 40]}}\n",
                    ":4: samples.threshold"),
    "integers high": ("kind: round\nsamples:\n  count: 3\n  agvs: {{integers: [1, {x}]}}\n",
                      ":4: samples.agvs"),
    "agvs": ("kind: round\nfixed: {{agvs: {x}}}\n", ":2: fixed.agvs"),
    "round": ("kind: round\nfixed: {{round: {x}}}\n", ":2: fixed.round"),
    "hours": ("kind: shift\nfixed: {{hours: {x}}}\n", ":2: fixed.hours"),
    "leak time": ("kind: patrol\nfixed: {{leak_time: {x}}}\n", ":2: fixed.leak_time"),
    "threshold": ("kind: patrol\nfixed: {{threshold: {x}}}\n", ":2: fixed.threshold"),
    "max time": ("kind: patrol\nfixed: {{max_time: {x}}}\n", ":2: fixed.max_time"),
    "noise": ("kind: patrol\nfixed: {{noise_scale: {x}}}\n", ":2: fixed.noise_scale"),
    "leak x": ("kind: patrol\nfixed: {{leak: [{x}, 6.0]}}\n", ":2: fixed.leak"),
    "waypoint": ("kind: patrol\nroutes: {{r: [[1.2, 1.2], [{x}, 1.2]]}}\nfixed: {{route: r}}\n",
                 ":2: routes"),
}


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(field=st.sampled_from(sorted(TEMPLATES)), x=numbers)
def test_any_number_in_any_field_is_a_bounded_study_or_one_line_naming_it(tmp_path, field, x):
    text, where = TEMPLATES[field]
    path = write(tmp_path, text.format(x=yaml_number(x)))
    try:
        study = load_study(path)
    except ConfigError as err:
        message = str(err)
        assert "\n" not in message
        assert message.startswith(f"{path}{where}"), message
        return
    assert 1 <= len(study.runs) <= MAX_STUDY_RUNS
    for run in study.runs:   # what was accepted is finite, so the run has a bounded horizon
        for value in run.inputs.values():
            if isinstance(value, float):
                assert math.isfinite(value)
