"""A study's time estimated before it runs (`study --dry-run`), and replicates under other seeds
reported side by side (`report A B`)."""

from __future__ import annotations

import json
import re
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim.cli import main
from factory_sim.limits import DRY_RUN_SAMPLES
from factory_sim.study import estimate as estimate_module
from factory_sim.study import load_study
from factory_sim.study.estimate import estimate

ROUNDS = ("name: fleet\nkind: round\nseed: 1\nrepeats: 2\nfixed: {round: 3}\n"
          "grid: {agvs: [1, 2, 3]}\n")
SHIFTS = "kind: shift\nseed: 1\nfixed: {hours: 0.1}\ngrid: {agvs: [1, 2, 3]}\n"


def write(tmp_path: Path, text: str, name: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@settings(max_examples=40, deadline=None)
@given(runs=st.integers(1, 40), workers=st.integers(1, 8),
       cost=st.floats(0.0, 0.5).map(lambda x: round(x, 3)))
def test_the_estimate_scales_timed_samples_spread_over_the_plan(tmp_path_factory, runs,
                                                                 workers, cost):
    folder = tmp_path_factory.mktemp("s")
    study = load_study(write(folder, f"kind: round\nseed: 1\nrepeats: {runs}\n", "s.yaml"))
    timed = []

    def fake_execute(kind, inputs, seed):   # a run of fixed cost, recording which ran
        timed.append(seed)
        return "ok", {}, cost

    real = estimate_module.execute
    estimate_module.execute = fake_execute
    try:
        guess = estimate("round", list(study.runs), workers)
    finally:
        estimate_module.execute = real
    n = min(DRY_RUN_SAMPLES, runs)
    assert guess.sampled == len(timed) == n   # instant runs: every sample within the budget
    assert len(set(timed)) == n               # each a different run
    first = next(r.index for r in study.runs if r.seed == timed[0])
    assert abs(first - (runs - 1) / 2) <= runs / (2 * n) + 1   # the middle one first
    used = min(workers, runs)
    assert guess.workers == used and guess.pending == runs
    assert abs(guess.seconds - cost * runs / used) < 1e-9
    assert f"{n} sample run" in guess.describe() and f"{used} workers" in guess.describe()


def test_a_dry_run_estimates_from_sample_runs_and_creates_nothing(tmp_path, capsys):
    study, out = write(tmp_path, ROUNDS, "r.yaml"), tmp_path / "out"
    assert main(["study", str(study), "-o", str(out), "--dry-run", "--json"]) == 0
    said = json.loads(capsys.readouterr().out)
    assert not out.exists()
    assert said["runs"] == 6 and said["stored"] == 0 and said["estimate_s"] >= 0
    assert re.search(r"for 6 runs on \d+ workers, estimated from [1-5] sample runs? timed",
                     said["estimate"])
    assert main(["study", str(study), "-o", str(out), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["study", str(study), "-o", str(out), "--dry-run"]) == 0
    assert capsys.readouterr().out.endswith("6 already stored in "
                                            f"{out}; nothing left to run\n")


def cells(line: str) -> list[str]:
    return re.split(r"\s{2,}", line.strip())


def test_report_shows_two_seeds_side_by_side_with_each_folders_own_numbers(tmp_path, capsys):
    study = write(tmp_path, ROUNDS, "r.yaml")
    folders = [tmp_path / "seed7", tmp_path / "seed8"]
    for seed, folder in zip((7, 8), folders, strict=True):
        assert main(["study", str(study), "-o", str(folder), "--seed", str(seed), "-q"]) == 0
    capsys.readouterr()
    singles = []
    for folder in folders:
        assert main(["report", str(folder), "--no-plots"]) == 0
        lines = capsys.readouterr().out.splitlines()
        singles.append([cells(line) for line in lines[3:6]])   # the three fleet sizes
        head = cells(lines[1])
    assert main(["report", *map(str, folders), "--no-plots"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].endswith(f"in {folders[0]}") and lines[1].endswith(f"in {folders[1]}")
    blocks, labels = cells(lines[2]), cells(lines[3])
    assert blocks == head   # agvs, runs and each metric, spanning a column per seed
    assert labels == ["seed 7", "seed 8"] * (len(head) - 1)
    for row, (mine, theirs) in enumerate(zip(*singles, strict=True)):
        both = cells(lines[5 + row])
        assert both[0] == mine[0] == theirs[0]
        assert both[1::2] == mine[1:] and both[2::2] == theirs[1:]
    assert main(["report", *map(str, folders), "--no-plots", "--json"]) == 0
    reports = json.loads(capsys.readouterr().out)["reports"]
    assert [r["seed"] for r in reports] == [7, 8]
    assert reports[0]["groups"] != reports[1]["groups"]   # other seeds, other draws


def test_report_refuses_folders_of_other_studies_before_writing_anything(tmp_path, capsys):
    rounds, shifts = tmp_path / "rounds", tmp_path / "shifts"
    assert main(["study", str(write(tmp_path, ROUNDS, "r.yaml")), "-o", str(rounds), "-q"]) == 0
    assert main(["study", str(write(tmp_path, SHIFTS, "s.yaml")), "-o", str(shifts), "-q"]) == 0
    capsys.readouterr()
    assert main(["report", str(rounds), str(shifts)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert f"{shifts} holds a shift study, {rounds} a round study" in err
    assert not (rounds / "runs.csv").exists() and not (shifts / "runs.csv").exists()
