"""Competition rounds: every arrangement finishes, scores in full, and never collides."""

import contextlib
import dataclasses
import io
import itertools
import json

import pytest
import simpy
from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim import run_round
from factory_sim.competition import RoundError, arrangements
from factory_sim.config.layout import DelayConfig
from factory_sim.fleet.dispatch import DISPATCH_POLICIES
from factory_sim.fleet.traffic import WindowTraffic
from factory_sim.routing import router_for

CASES = list(itertools.product((1, 2, 3), ("sw", "ne"), ("2019", "2022")))


@pytest.mark.parametrize(("agvs", "start", "rules"), CASES)
def test_all_36_round_3_arrangements_score_in_full(field, agvs, start, rules):
    """Each arrangement: finished, full score inside the slot, no collision, no deadlock."""
    for boxes in arrangements(3):
        r = run_round(3, boxes, agvs, start, rules, seed=0, floor=field)
        assert r.finished, boxes
        assert r.score == r.max_score, boxes
        assert r.time_s <= 600.0
        assert (r.collisions, r.deadlocks) == (0, 0), boxes
        assert r.part_errors == (), boxes


def test_there_are_36_round_3_arrangements_and_15_for_round_2():
    """Round 3 holds a part of each type (thesis §3.3.3): 3^4 less those missing a type."""
    assert len(arrangements(3)) == 36 and len(set(arrangements(3))) == 36
    assert all(set(a) == set("RGB") for a in arrangements(3))
    assert len(arrangements(2)) == 15 and all("G" in a for a in arrangements(2))
    assert arrangements(1) == ["BBBB"]


def test_every_part_ends_in_exactly_one_outgoing_slot(field):
    r = run_round(3, "RRGB", 3, "sw", "2022", floor=field)
    final = {}
    for e in r.event_log:
        if e["kind"] == "drop":
            final[e["part"]] = e["place"]
    assert sorted(final) == [0, 1, 2, 3]
    assert len(set(final.values())) == 4
    assert all(place.startswith("out") for place in final.values())


def test_same_seed_same_event_log_and_seeds_can_differ(field):
    delay = DelayConfig("exponential", s=4.0)
    a = run_round(3, None, 2, seed=7, delay=delay, floor=field)
    b = run_round(3, None, 2, seed=7, delay=delay, floor=field)
    assert a.event_log == b.event_log
    others = [run_round(3, None, 2, seed=s, delay=delay, floor=field).event_log
              for s in range(8, 12)]
    assert any(log != a.event_log for log in others)


def test_default_arrangement_is_drawn_from_the_seed_within_the_round(field):
    assert run_round(1, seed=3, floor=field).boxes == "BBBB"
    round2 = {run_round(2, seed=s, floor=field).boxes for s in range(12)}
    assert all(set(b) <= {"G", "B"} and "G" in b for b in round2) and len(round2) > 1
    round3 = {run_round(3, seed=s, floor=field).boxes for s in range(12)}
    assert all(set(b) == {"R", "G", "B"} for b in round3) and len(round3) > 1


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10**6))
def test_round_all_sets_a_like_for_like_round_3_beside_table_6_1(seed):
    """The thesis' round 3 had a raw, a semi and a processed part (and a fourth it lost): so has
    the round-3 row `round all` draws, whatever the seed."""
    from factory_sim.cli import main
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["round", "all", "--json", "--seed", str(seed)]) == 0
    third = json.loads(out.getvalue())["rounds"][2]
    assert third["round"] == 3 and sorted(set(third["boxes"])) == ["B", "G", "R"]
    assert len(third["boxes"]) == 4


def test_the_dispatcher_cannot_see_unread_types(field):
    """Until the first RFID read, the run is the same whatever the parts are."""
    def until_first_read(boxes):
        log = run_round(3, boxes, 2, floor=field).event_log
        first = next(i for i, e in enumerate(log) if e["kind"] == "read")
        return [e for e in log[:first] if e["kind"] != "part"]
    assert until_first_read("RGBB") == until_first_read("BBGR") == until_first_read("GGRB")


def test_a_full_machine_accepts_no_new_part(field):
    """Between a part reaching a lane's output and its pick-up, nothing is dropped at the input."""
    r = run_round(3, "RRGB", 3, delay=DelayConfig("uniform", low_s=5, high_s=40), seed=2,
                  floor=field)
    lanes = {m.input: m.output for m in field.machines}
    full = set()
    for e in r.event_log:
        if e["kind"] == "process":
            full.add(e["output"])
        elif e["kind"] == "pick" and e["place"] in full:
            full.discard(e["place"])
        elif e["kind"] == "drop" and e["place"] in lanes:
            assert lanes[e["place"]] not in full
    assert r.finished


def test_scores_of_a_round_cut_short(field):
    """2019 counts processed parts delivered; 2022 counts every correct placement."""
    r19 = run_round(3, "RGBB", 1, rules="2019", limit_s=80, floor=field)
    r22 = run_round(3, "RGBB", 1, rules="2022", limit_s=80, floor=field)
    assert not r19.finished and r19.time_s == 80
    assert r19.score == r19.delivered < 4 and r19.max_score == 4
    assert r22.max_score == 3 + 2 + 1 + 1
    assert r22.score == sum(p["correct"] for p in r22.placements) > r19.score


def test_rounds_take_a_plausible_time_for_the_kit_robot(field):
    """One kit AGV at 0.2 m/s: between one and four minutes, like the real field."""
    for n in (1, 2, 3):
        r = run_round(n, floor=field)
        assert 60 < r.time_s < 240


def test_a_round_stops_at_its_last_delivery(field):
    """The clock stops at the drop that completes the round, not at some later event."""
    for agvs in (1, 2, 3):
        for boxes in ("RGBB", "RRGB", "BGRG"):
            r = run_round(3, boxes, agvs, floor=field)
            outgoing = [e["t"] for e in r.event_log
                        if e["kind"] == "drop" and e["place"].startswith("out")]
            assert len(outgoing) == 4 and r.time_s == round(max(outgoing), 3)


@settings(max_examples=40, deadline=None)
@given(trips=st.lists(st.tuples(st.integers(0, 100), st.floats(0, 30)), min_size=1, max_size=12))
def test_reservations_never_delay_a_lone_agv(field, kit_agv, trips):
    """Why a lone AGV books nothing: an AGV's windows never conflict with its own, so every
    route it asks for, on arrival or after a pause, is granted at once."""
    places = sorted(field.places)
    router = router_for(field, kit_agv)
    traffic = WindowTraffic(simpy.Environment(), field, router, kit_agv, {0: "start_sw"})
    at, now = places[0], 0.0
    for k, pause_s in trips:
        dest = places[k % len(places)]
        if dest == at:
            continue
        route = router.route(at, dest)
        assert traffic.request(0, route, now).start == now
        now += route.duration_s + pause_s
        at = dest


def test_a_second_agv_helps_where_bodies_leave_room(field):
    """Round 1 has room for two bodies at work; in round 3 the machines' lanes, 0.15 m apart
    for 0.20 m wide robots, leave a second AGV little to do, but it costs no time on average."""
    assert run_round(1, "BBBB", 2, floor=field).time_s < 0.8 * run_round(1, "BBBB", 1,
                                                                         floor=field).time_s
    times = {k: sum(run_round(3, b, k, floor=field).time_s for b in arrangements(3))
             for k in (1, 2)}
    assert times[2] <= times[1]


def test_the_audit_catches_collisions_when_nothing_is_reserved(field):
    """With traffic management switched off, several AGVs do collide: the audit can fail."""
    hits = sum(run_round(3, b, 3, traffic="none", floor=field).collisions
               for b in arrangements(3)[:10])
    assert hits > 0


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), agvs=st.integers(1, 5),
       start=st.sampled_from(["sw", "ne"]), rules=st.sampled_from(["2019", "2022"]),
       dispatch=st.sampled_from(sorted(DISPATCH_POLICIES)),
       delay=st.one_of(st.builds(DelayConfig, kind=st.just("exponential"), s=st.floats(0, 8)),
                       st.builds(lambda lo, w: DelayConfig("uniform", low_s=lo, high_s=lo + w),
                                 st.floats(0, 5), st.floats(0, 10))))
def test_invariants_hold_for_any_seed_fleet_and_delay(field, seed, agvs, start, rules, dispatch,
                                                      delay):
    r = run_round(3, None, agvs, start, rules, seed, dispatch=dispatch, delay=delay, floor=field)
    assert r.collisions == 0 and r.deadlocks == 0 and r.part_errors == ()
    assert r.finished and r.score == r.max_score


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"round": 4}, "not a round"), ({"round": 3, "boxes": "RGX"}, "unknown part letter 'X'"),
    ({"round": 1, "boxes": "RGBB"}, "round 1 has no raw"), ({"round": 3, "boxes": "RGB"}, "4"),
    ({"round": 3, "agvs": 0}, "at least one AGV"), ({"round": 2, "boxes": "BBBB"}, "semi"),
    ({"round": 3, "rules": "2030"}, "rule set"),
    ({"round": 3, "start": "nw"}, "start area")])
def test_bad_round_options_are_refused(field, kwargs, message):
    with pytest.raises(RoundError, match=message):
        run_round(floor=field, **kwargs)


def test_result_dict_has_the_json_keys(field):
    d = run_round(3, "RGBB", 2, "sw", "2019", 0, floor=field).to_dict()
    for key in ("round", "boxes", "agvs", "rules", "seed", "score", "max_score", "delivered",
                "placements", "finished", "time_s", "collisions", "deadlocks", "distance_m",
                "events"):
        assert key in d
    assert len(d["distance_m"]) == 2 and d["events"] > 0
    assert dataclasses.is_dataclass(run_round(1, floor=field))
