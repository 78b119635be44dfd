"""Parts arriving by schedule, orders with due times and their tardiness, and the default
continuous supply left exactly as it was."""

import json
from dataclasses import replace
from operator import itemgetter

import pytest

from factory_sim.arrivals import arrivals_from_rates, read_arrivals
from factory_sim.config import ConfigError, build
from factory_sim.config.layout import RateConfig, SupplyConfig
from factory_sim.config.shipped import agv_for_layout, load_layout
from factory_sim.fleet.model import FloorModel
from factory_sim.floor import Floor
from factory_sim.parts import PartType
from factory_sim.shift import run_shift
from factory_sim.shift_kpis import tardiness


@pytest.fixture(scope="module")
def grid():
    return Floor(*load_layout("factory_grid.yaml"))


def _csv(tmp_path, text: str, name: str = "arrivals.csv") -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _continuous_shift_as_before(floor, agvs, hours, seed):
    """A shift built the way it was before schedules existed: the reference the default supply
    must still match record for record."""
    types = (PartType.RAW, PartType.SEMI, PartType.PROCESSED)
    run = FloorModel(floor, agvs, agv_for_layout(floor.layout, floor.source, None,
                                                 "factory_agv.yaml"), "sw", seed=seed,
                     part_types=types)
    run.plant.run_continuously(floor.layout.supply or SupplyConfig())
    for place in floor.places_of_kind("incoming"):
        run.plant.add_part(types[int(run.rng.integers(3))], place.name)
    run.run_until(run.env.event(), hours * 3600.0)
    return sorted(run.log, key=itemgetter(0))


@pytest.mark.parametrize(("agvs", "seed"), [(1, 3), (5, 11), (12, 7)])
def test_the_default_supply_writes_the_event_log_it_always_did(grid, agvs, seed):
    result = run_shift(agvs=agvs, hours=0.4, seed=seed, floor=grid, audit=False)
    assert result.supply == "continuous" and result.orders == 0
    assert result.event_log.records == tuple(_continuous_shift_as_before(grid, agvs, 0.4, seed))


def test_scheduled_parts_arrive_at_their_times_with_their_types(grid, tmp_path):
    rows = [(0.0, "R"), (0.0, "b"), (95.5, "semi"), (400.0, "G"), (1000.0, "processed")]
    path = _csv(tmp_path, "time_s,type\n" + "".join(f"{t},{k}\n" for t, k in rows))
    result = run_shift(agvs=3, hours=0.5, seed=2, floor=grid, arrivals=path)
    arrivals = [r for r in result.event_log.records if r[1] == "part"]
    assert [r[0] for r in arrivals] == [t for t, _ in rows]
    first_seen = {}
    for r in result.event_log.records:   # a part's type as first read or picked
        if r[1] in ("read", "pick"):
            first_seen.setdefault(r[3], r[-1])
    want = {"R": "R", "b": "B", "semi": "G", "G": "G", "processed": "B"}
    for (_, kind), rec in zip(rows, arrivals, strict=True):
        assert first_seen.get(rec[2], want[kind]) == want[kind]
    assert result.supply == "schedule" and result.arrived == 5 and result.backlog == 0
    assert result.collisions == 0 and result.part_errors == ()


def test_an_arrival_with_no_free_slot_waits_for_one_emptied_and_restocked(grid, tmp_path):
    slots = len(grid.places_of_kind("incoming"))
    path = _csv(tmp_path, "time_s,type\n" + "0,R\n" * (slots + 1))
    result = run_shift(agvs=2, hours=0.5, seed=0, floor=grid, arrivals=path)
    log = result.event_log.records
    placed = [r for r in log if r[1] == "part"]
    first_take = min(r[0] for r in log if r[1] == "pick" and r[4].startswith("in_"))
    refill_s = (grid.layout.supply or SupplyConfig()).refill_s
    assert [r[0] for r in placed[:slots]] == [0.0] * slots
    assert placed[slots][0] == pytest.approx(first_take + refill_s)
    series = result.queue_series
    assert series["backlog"][0] == 1 and series["backlog"][-1] == 0


def test_tardiness_of_a_hand_made_case():
    # on time; 60 s late; open and due before the end (late by 100 s to the end); open but due
    # after the end (not late); and one that never reached the floor, due 50 s before the end
    late = tardiness({0: 100.0, 1: 200.0, 2: 300.0, 3: 500.0}, {0: 90.0, 1: 260.0}, 400.0,
                     unplaced=[350.0])
    assert (late.orders, late.late, late.open) == (5, 3, 3)
    assert late.mean_s == pytest.approx((60 + 100 + 50) / 5)
    assert late.max_s == pytest.approx(100.0)
    assert late.late_share == pytest.approx(0.6)


@pytest.mark.parametrize("seed", [0, 5])
def test_a_tighter_due_time_makes_more_orders_late(grid, seed):
    shifts = [run_shift(agvs=4, hours=0.5, seed=seed, floor=grid, audit=False, due_after_s=d)
              for d in (0.0, 600.0, 1800.0)]
    now, soon, later = shifts
    assert now.orders == now.arrived and now.late == now.orders   # nothing is done at once
    assert now.late >= soon.late >= later.late == 0
    assert now.mean_tardiness_s > soon.mean_tardiness_s
    assert now.max_tardiness_s <= 1800.0 and 0 < soon.late_share < 1


def test_rates_change_through_the_shift(grid):
    rates = (RateConfig(0.0, raw_per_h=3600.0), RateConfig(1.0), RateConfig(2.0, semi_per_h=1800))
    drawn = arrivals_from_rates(rates, 3 * 3600.0, seed=4)
    first = [a for a in drawn if a.t < 3600]
    assert {a.type for a in first} == {PartType.RAW}
    assert not [a for a in drawn if 3600 <= a.t < 7200]
    assert {a.type for a in drawn if a.t >= 7200} == {PartType.SEMI}
    assert abs(len(first) - 3600) < 4 * 60 and abs(len(drawn) - len(first) - 1800) < 4 * 43
    assert [a.t for a in drawn] == sorted(a.t for a in drawn)
    assert drawn == arrivals_from_rates(rates, 3 * 3600.0, seed=4)


def test_rates_and_a_csv_named_in_the_layout_feed_a_shift(grid, tmp_path):
    _csv(tmp_path, "time_s,type,due_s\n10,R,900\n20,B,\n")
    layout = replace(grid.layout, supply=SupplyConfig(arrivals="arrivals.csv", due_after_s=60))
    floor = Floor(layout, str(tmp_path / "layout.yaml"))
    result = run_shift(agvs=2, hours=0.3, seed=1, floor=floor)
    assert [r[0] for r in result.event_log.records if r[1] == "part"] == [10.0, 20.0]
    assert result.orders == 2 and result.supply == "schedule"
    rated = Floor(replace(grid.layout, supply=SupplyConfig(rates=(RateConfig(0, 40, 40, 40),))),
                  grid.source)
    result = run_shift(agvs=3, hours=0.5, seed=1, floor=rated)
    assert result.supply == "rates" and 30 < result.arrived < 90 and result.orders == 0


def test_rates_must_start_in_order_and_not_beside_a_csv():
    with pytest.raises(ConfigError, match="from_h must increase"):
        build(SupplyConfig, {"rates": [{"from_h": 2}, {"from_h": 1}]})
    with pytest.raises(ConfigError, match="not both"):
        build(SupplyConfig, {"arrivals": "a.csv", "rates": [{"from_h": 0}]})


@pytest.mark.parametrize(("text", "line", "field"), [
    ("time_s,type\n10,R\nten,G\n", 3, "time_s: 'ten' is not a number"),
    ("time_s,type\n10,R\n9000,G\n", 3, "time_s: 9000 s is outside the shift (0 to 3600 s)"),
    ("time_s,type\n-1,R\n", 2, "time_s: -1 s is outside the shift"),
    ("time_s,type\n10,R\n20,X\n", 3, "type: 'X' is not a part type"),
    ("time_s,type\n10,R\n5,G\n", 3, "time_s: 5 s is before the line above"),
    ("time_s,type,due_s\n10,R,5\n", 2, "due_s: 5 s is before the part arrives"),
    ("time_s,type,due_s\n10,R,soon\n", 2, "due_s: 'soon' is not a number"),
    ("time_s,type\n10,R,700\n", 2, "3 fields, the header has 2"),
    ("when,what\n10,R\n", 1, "header: 'when,what' is not time_s,type"),
    ("time_s,type\n10,R\nnan,G\n", 3, "time_s: nan is not a finite number"),
])
def test_a_bad_arrivals_csv_is_one_line_naming_file_line_and_field(cli, tmp_path, text, line,
                                                                    field):
    path = _csv(tmp_path, text)
    result = cli("shift", "--agvs", "1", "--hours", "1", "--arrivals", path)
    assert result.returncode == 2 and result.stdout == ""
    message = result.stderr.strip()
    assert "\n" not in message and "Traceback" not in message
    assert message.startswith(f"factory-sim: error: {path}:{line}: {field}")
    with pytest.raises(ConfigError):
        read_arrivals(path, 3600.0)


def test_json_carries_orders_tardiness_and_every_kpi(cli, tmp_path):
    path = _csv(tmp_path, "time_s,type,due_s\n0,R,600\n0,G,\n30,B,60\n")
    result = cli("shift", "--agvs", "2", "--hours", "0.25", "--arrivals", path,
                 "--due-after", "300", "--json")
    assert result.returncode == 0, result.stderr
    d = json.loads(result.stdout)
    assert d["supply"] == "schedule" and d["arrived"] == 3 and d["orders"] == 3
    for key in ("late", "late_share", "mean_tardiness_s", "max_tardiness_s", "open_orders",
                "throughput_by_hour", "queues", "queue_series", "lane_use"):
        assert key in d
    assert d["late"] >= 1   # a processed part due 30 s after it arrives cannot make it
    for state, per_agv in d["time_in_state_s"].items():
        assert len(per_agv) == 2, state
    assert [sum(s) for s in zip(*d["time_in_state_s"].values(), strict=True)] == \
        pytest.approx([900.0, 900.0], abs=0.01)
    bad = cli("shift", "--agvs", "1", "--due-after", "-5")
    assert bad.returncode == 2 and "--due-after" in bad.stderr
