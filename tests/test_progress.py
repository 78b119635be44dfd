"""Long commands show their progress on stderr: a bar on a terminal, plain lines every few
seconds in a pipe or a log, nothing with --quiet."""

from __future__ import annotations

import io
import json
import re
import subprocess
import sys

from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim.cli import main
from factory_sim.cli.progress import progress_bar
from factory_sim.search import STRATEGIES

CLOCK = r"(?:\d+:)?\d+:\d\d"   # [h:]m:ss
LINE = re.compile(rf"^(?P<label>.+): (?P<done>\d+)/(?P<total>\d+), (?:(?P<elapsed>{CLOCK}) "
                  rf"elapsed(?:, (?P<left>{CLOCK}) left)?|done in (?P<took>{CLOCK}))$")
TINY_STUDY = ("name: tiny\nkind: round\nseed: 4\nrepeats: 3\nfixed: {round: 3}\n"
              "grid: {agvs: [1, 2]}\n")


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def seconds(text: str) -> int:
    total = 0
    for part in text.split(":"):
        total = total * 60 + int(part)
    return total


@settings(max_examples=60, deadline=None)
@given(total=st.integers(1, 400), steps=st.lists(st.tuples(st.floats(0, 12), st.integers(0, 9)),
                                                  max_size=60))
def test_lines_in_a_pipe_come_every_few_seconds_with_done_total_and_time_left(total, steps):
    clock, out = Clock(), io.StringIO()
    show = progress_bar("work", stream=out, clock=clock, every_s=5.0)
    calls, done = [], 0
    for dt, more in [(0.0, 0), *steps]:
        clock.now += dt
        done = min(total, done + more)
        calls.append((clock.now, done))
        show(done, total)
    clock.now += 1.0
    calls.append((clock.now, total))
    show(total, total)

    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue()
    parsed = [LINE.match(line) for line in lines]
    assert all(parsed), lines
    # which calls printed: the first, the last, and any call 5 s or more after the last line
    printed, last = [], None
    for i, (t, d) in enumerate(calls):
        if d >= total or last is None or t - last >= 5.0:
            printed.append(i)
            last = t
    assert len(lines) == len(printed)
    t0, d0 = calls[0]
    for m, i in zip(parsed, printed, strict=True):
        t, d = calls[i]
        assert (m["label"], int(m["done"]), int(m["total"])) == ("work", d, total)
        if d >= total:
            assert seconds(m["took"]) == int(t - t0)
            continue
        assert seconds(m["elapsed"]) == int(t - t0)
        if d > d0:   # the rate so far, over what is left
            assert seconds(m["left"]) == int((t - t0) / (d - d0) * (total - d))
        else:
            assert m["left"] is None


def test_a_bar_on_a_terminal_is_redrawn_in_place_and_ends_its_line():
    clock, out = Clock(), Terminal()
    show = progress_bar("work", stream=out, clock=clock)
    for done in range(11):
        clock.now += 0.5
        show(done, 10)
        if done == 4:
            show.break_line()   # a message half-way starts on a line of its own
            print("note", file=out)
    text = out.getvalue()
    assert text.count("\r") == 11 and text.endswith("10/10\033[K\n")
    assert "\033[K\nnote\n\r" in text
    assert "#" * 30 in text.splitlines()[-1]


def test_quiet_shows_nothing():
    assert progress_bar("work", quiet=True) is None


def study_lines(stderr: str) -> list[re.Match]:
    return [m for m in map(LINE.match, stderr.splitlines()) if m and m["label"] == "tiny"]


def test_a_study_whose_stderr_is_a_pipe_prints_progress_lines(tmp_path):
    """`factory-sim study FILE -o DIR | cat` as a log sees it: plain lines on stderr, from
    0/6 to 6/6, never a bar; stdout keeps its one summary line."""
    study = tmp_path / "tiny.yaml"
    study.write_text(TINY_STUDY)
    p = subprocess.run([sys.executable, "-m", "factory_sim.cli", "study", str(study), "-o",
                        str(tmp_path / "out"), "--workers", "2"],
                       capture_output=True, text=True, timeout=120)   # stderr is a pipe
    assert p.returncode == 0, p.stderr
    assert "\r" not in p.stderr
    lines = study_lines(p.stderr)
    assert len(lines) >= 2 and len(lines) == len(p.stderr.splitlines())
    done = [int(m["done"]) for m in lines]
    assert done[0] == 0 and done[-1] == 6 and done == sorted(done)
    assert {int(m["total"]) for m in lines} == {6}
    assert lines[-1]["took"] is not None
    assert p.stdout.splitlines() == [f"tiny: 6 runs, 0 were stored, ran 6; results in "
                                     f"{tmp_path / 'out'}"]


def test_quiet_silences_a_study_and_a_resumed_study_counts_from_what_is_stored(tmp_path,
                                                                                capsys):
    study = tmp_path / "tiny.yaml"
    study.write_text(TINY_STUDY)
    out = str(tmp_path / "out")
    assert main(["study", str(study), "-o", out, "--workers", "1", "--quiet"]) == 0
    assert capsys.readouterr().err == ""
    assert main(["study", str(study), "-o", out, "--workers", "1"]) == 0
    lines = study_lines(capsys.readouterr().err)
    assert [int(m["done"]) for m in lines] == [6]   # all stored: one line, done


def test_patrol_search_all_any_case_shows_one_step_per_strategy(capsys):
    args = ["patrol", "--max-time", "4", "--json"]
    assert main([*args, "--search", "ALL"]) == 0
    captured = capsys.readouterr()
    lines = [LINE.match(line) for line in captured.err.splitlines()]
    assert all(lines) and {m["label"] for m in lines} == {"patrol, every search strategy"}
    names = sorted(STRATEGIES)
    assert int(lines[0]["done"]) == 0 and int(lines[-1]["done"]) == len(names)
    assert {int(m["total"]) for m in lines} == {len(names)}
    results = json.loads(captured.out)["results"]
    assert [r["search"] for r in results] == names
    # each strategy's result is the one its own run gives
    assert main([*args, "--search", names[-1].upper(), "--quiet"]) == 0
    alone = json.loads(capsys.readouterr().out)
    drop = ("speed_over_real_time", "wall_time_s")
    assert {k: v for k, v in results[-1].items() if k not in drop} == \
        {k: v for k, v in alone.items() if k not in drop}
