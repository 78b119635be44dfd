"""The Robot@Factory Lite floor graph built from the shipped layout."""

import dataclasses
import math

import pytest

from factory_sim.audit import crossing_edges
from factory_sim.config import build
from factory_sim.config.layout import LayoutConfig
from factory_sim.config.shipped import load_layout
from factory_sim.floor import Floor, FloorError
from factory_sim.routing import Router


def test_every_place_is_a_lane_end(field):
    """Docks and start areas are leaves: a route can end there but never pass through."""
    for node in [p.node for p in field.places.values()] + [s.node for s in field.starts.values()]:
        assert field.graph.degree(node) == 1


def test_places_and_starts_of_the_2019_field(field):
    """Four incoming and outgoing slots, four machine lanes, SW and NE starts."""
    kinds = [p.kind for p in field.places.values()]
    assert kinds.count("incoming") == 4 and kinds.count("outgoing") == 4
    assert kinds.count("machine_input") == 4 and kinds.count("machine_output") == 4
    assert set(field.starts) == {"sw", "ne"}


def test_docks_stand_off_from_parts_by_the_tool_reach(field):
    """A dock is half a part plus the tool offset before the part, on the part's lane."""
    for p in field.places.values():
        assert math.dist(p.dock_at, p.part_at) == pytest.approx(0.11)


def test_machine_walls_cut_the_lanes(field, kit_agv):
    """No edge joins a machine's input side to its output side through the machine."""
    assert not field.graph.has_edge("a1_in", "a1_out")
    path_nodes = Router(field, kit_agv).route("a1_in", "a1_out").nodes
    xs = [field.pos[n][0] for n in path_nodes]
    assert min(xs) < -0.7   # it must go round by the west line and back along another lane


def test_edge_lengths_come_from_geometry(field):
    for u, v, d in field.graph.edges(data=True):
        assert d["length"] == pytest.approx(math.dist(field.pos[u], field.pos[v]))
        assert d["length"] > 0


def test_no_two_edges_cross_away_from_a_node(field):
    """Every crossing of printed lines is a node, so crossing edges cannot exist."""
    assert crossing_edges(field) == []


def test_graph_is_immutable(field):
    with pytest.raises(Exception, match="Frozen"):
        field.graph.add_edge("a", "b")


def test_routes_count_turns(field, kit_agv):
    """The fastest route's time is its length at line speed plus every turn at the turn rate."""
    router = Router(field, kit_agv)
    route = router.route("in1", "out4")
    turns = route.duration_s - route.length_m / kit_agv.line_speed_mps
    assert turns == pytest.approx(kit_agv.turn_s(90) * round(turns / kit_agv.turn_s(90)))
    assert turns > 0


def test_turn_cost_changes_the_choice(field, kit_agv):
    """With very slow turns the router prefers a longer route with fewer turns."""
    slow = Router(field, dataclasses.replace(kit_agv, turn_rate_dps=5.0)).route("in4", "out1")
    fast = Router(field, dataclasses.replace(kit_agv, turn_rate_dps=10_000.0)).route("in4", "out1")
    assert slow.length_m >= fast.length_m
    n_turns = [sum(1 for a, d in zip(r.arrive_s, r.depart_s, strict=True) if d > a)
               for r in (slow, fast)]
    assert n_turns[0] <= n_turns[1]


def _layout_dict():
    layout, _ = load_layout()
    return dataclasses.asdict(layout)


def test_a_dock_off_every_line_is_refused():
    d = _layout_dict()
    d["places"][0]["part_at"] = [0.3, 0.3]
    with pytest.raises(FloorError, match=r"in1.*not on a guide line"):
        Floor(build(LayoutConfig, d))


def test_an_unreachable_place_is_refused():
    d = _layout_dict()
    d["walls"] = [*d["walls"], {"name": "block", "min": [-0.76, 0.38], "max": [-0.72, 0.40]}]
    with pytest.raises(FloorError, match="in1"):
        Floor(build(LayoutConfig, d))


def test_the_crossing_check_finds_edges_that_cross_between_nodes():
    """On a graph whose two diagonals cross without a node, the audit's geometry sees it."""
    import networkx as nx

    class TwoDiagonals:
        def __init__(self):
            self.pos = {"a": (0.0, 0.0), "b": (1.0, 1.0), "c": (0.0, 1.0), "d": (1.0, 0.0)}
            self.graph = nx.Graph([("a", "b"), ("c", "d")])

        def length(self, u, v):
            return math.dist(self.pos[u], self.pos[v])

        def derived(self, key, make):
            return make()

    assert crossing_edges(TwoDiagonals()) == [(("a", "b"), ("c", "d"))]


def test_a_back_off_longer_than_a_dock_lane_is_refused(field, kit_agv):
    """A robot whose back-off would take it off the end of a dock's lane is named with the
    lane it does not fit."""
    shortest = min(field.length(n, next(iter(field.graph.neighbors(n))))
                   for n in field.place_of_node)
    Router(field, dataclasses.replace(kit_agv, back_off_m=shortest * 0.99))
    with pytest.raises(FloorError, match=r"back_off_m .* is not shorter than the lane of"):
        Router(field, dataclasses.replace(kit_agv, back_off_m=shortest))

