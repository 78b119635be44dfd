"""Replaying a run for pictures: positions come from the event log and respect its timing."""

import math

from factory_sim import run_round
from factory_sim.replay import Replay


def test_replay_puts_each_agv_on_its_route_at_the_logged_times(field):
    r = run_round(3, "RGBB", 2, floor=field)
    replay = Replay(list(r.event_log), field)
    starts = {s.node for s in field.starts.values()}
    for e in r.event_log:
        if e["kind"] == "move":
            if e["to"] not in starts:   # reaching a start area, it leaves the field at once
                assert replay.agv_at(e["agv"], e["until"]) == field.pos[e["to"]]
            mid = replay.agv_at(e["agv"], (e["t"] + e["until"]) / 2)
            a, b = field.pos[e["node"]], field.pos[e["to"]]
            assert math.isclose(math.dist(a, mid) + math.dist(mid, b), math.dist(a, b))
            heading = replay.agv_pose(e["agv"], (e["t"] + e["until"]) / 2)[2]
            assert math.isclose(heading, math.atan2(b[1] - a[1], b[0] - a[0]))


def test_parts_are_grey_until_read_and_end_in_the_outgoing_warehouse(field):
    r = run_round(3, "RGBB", 1, floor=field)
    replay = Replay(list(r.event_log), field)
    assert {c for _, c in replay.parts_at(0.0).values()} == {"?"}
    final = replay.parts_at(r.time_s + 1)
    assert len(final) == 4 and all(c == "B" for _, c in final.values())
    outgoing = {p.part_at for p in field.places_of_kind("outgoing")}
    assert {p for p, _ in final.values()} == outgoing


def test_no_two_agvs_of_a_picture_share_a_colour():
    from factory_sim.viz.floor_plot import PART_COLOURS, agv_colour
    for fleet in range(1, 21):
        colours = [agv_colour(a, fleet) for a in range(fleet)]
        assert len(set(colours)) == fleet
        assert not set(colours) & set(PART_COLOURS.values())
