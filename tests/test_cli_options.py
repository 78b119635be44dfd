"""Options as a user writes them: names in any case, a delay's ends in either order said
plainly, and a round's footer naming everything it ran under."""

from __future__ import annotations

import json
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim.cli import main
from factory_sim.cli.common import UsageError
from factory_sim.cli.floor_cmds import delay_spec, parse_delay
from factory_sim.config.layout import DelayConfig


def run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(("written", "meant"), [
    (["--boxes", "rgbb", "--start", "NE"], ["--boxes", "RGBB", "--start", "ne"]),
    (["--boxes", "rGbB", "--start", "Sw", "--agvs", "2"],
     ["--boxes", "RGBB", "--start", "sw", "--agvs", "2"]),
])
def test_round_names_in_any_case_run_the_round_they_name(capsys, written, meant):
    code, out, err = run(capsys, "round", "3", "--json", *written)
    assert code == 0, err
    assert json.loads(out) == json.loads(run(capsys, "round", "3", "--json", *meant)[1])


def test_export_routes_takes_its_start_in_any_case(capsys):
    assert run(capsys, "export-routes", "--format", "json", "--start", "NE")[1] == \
        run(capsys, "export-routes", "--format", "json", "--start", "ne")[1]


def test_a_name_no_case_matches_is_still_refused_naming_the_option(capsys):
    for args in (["round", "3", "--start", "nw"], ["round", "3", "--boxes", "rgx"],
                 ["patrol", "--search", "ALLL"]):
        code, out, err = run(capsys, *args)
        assert code == 2 and out == "" and err.count("\n") == 1, err
        assert args[-2] in err


DELAYS = st.floats(0, 1e4, allow_nan=False).map(lambda x: round(x, 3))


@settings(max_examples=50, deadline=None)
@given(low=DELAYS, high=DELAYS)
def test_a_uniform_delay_takes_low_then_high_and_says_so_when_they_are_swapped(low, high):
    spec = f"uniform:{low!r},{high!r}"
    if low <= high:
        assert parse_delay(spec) == DelayConfig("uniform", low_s=low, high_s=high)
        return
    with pytest.raises(UsageError) as err:
        parse_delay(spec)
    message = str(err.value)
    assert f"low end {low!r} s is above the high end {high!r} s" in message
    assert f"uniform:{high!r},{low!r}" in message   # the spec it meant


@settings(max_examples=50, deadline=None)
@given(cfg=st.one_of(
    st.builds(lambda s: DelayConfig("fixed", s=s), DELAYS),
    st.builds(lambda s: DelayConfig("exponential", s=s), DELAYS),
    st.builds(lambda lo, w: DelayConfig("uniform", low_s=lo, high_s=round(lo + w, 3)),
              DELAYS, DELAYS)))
def test_the_footers_delay_is_the_option_that_runs_it_again(cfg):
    assert parse_delay(delay_spec(cfg)) == cfg


def footer(capsys, *args: str) -> str:
    code, out, err = run(capsys, "round", "3", "--boxes", "RGBB", *args)
    assert code == 0, err
    return next(line for line in out.splitlines() if line.startswith("rules "))


def test_the_round_footer_names_delay_dispatch_traffic_and_routes(capsys):
    runs = {
        (): ("fixed:0", "nearest", "windows", "router"),
        ("--machine-delay", "uniform:2,8"): ("uniform:2,8", "nearest", "windows", "router"),
        ("--machine-delay", "exp:5", "--dispatch", "in-order"):
            ("exp:5", "in-order", "windows", "router"),
        ("--traffic", "none", "--agvs", "2"): ("fixed:0", "nearest", "none", "router"),
        ("--routes", "tables"): ("fixed:0", "nearest", "windows", "tables"),
    }
    footers = {args: footer(capsys, *args) for args in runs}
    assert len(set(footers.values())) == len(runs)   # every saved table tells its run apart
    for args, (delay, dispatch, traffic, routes) in runs.items():
        assert re.fullmatch(rf"rules 2019, start sw, seed 0, machine delay {delay}, dispatch "
                            rf"{dispatch}, traffic {traffic}, routes {routes}", footers[args])
