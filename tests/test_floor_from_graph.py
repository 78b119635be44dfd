"""A floor from a networkx graph a user already has."""

import networkx as nx
import pytest

import factory_sim as fs
from factory_sim.config import ConfigError
from factory_sim.floor import Floor

PLACES = {"in1": "incoming", "in2": "incoming", "out1": "outgoing", "out2": "outgoing",
          "a_in": "machine_input", "a_out": "machine_output",
          "b_in": "machine_input", "b_out": "machine_output"}
MACHINES = [{"name": "A", "type": "A", "input": "a_in", "output": "a_out"},
            {"name": "B", "type": "B", "input": "b_in", "output": "b_out"}]
LEAVES = {"in1": ((0, 2.6), (0, 2)), "in2": ((1, 2.6), (1, 2)), "out1": ((1, -0.6), (1, 0)),
          "out2": ((2, -0.6), (2, 0)), "a_in": ((-0.6, 1), (0, 1)), "a_out": ((2.6, 1), (2, 1)),
          "b_in": ((-0.6, 0), (0, 0)), "b_out": ((2.6, 2), (2, 2)), "home": ((-0.6, 2), (0, 2))}


def grid_with_lanes() -> nx.Graph:
    """A 3 x 3 grid, 1 m apart, with lane ends for the warehouses, two machines and a start."""
    g = nx.grid_2d_graph(3, 3)
    nx.set_node_attributes(g, {n: (float(n[0]), float(n[1])) for n in g}, "pos")
    for name, (at, junction) in LEAVES.items():
        g.add_node(name, pos=at)
        g.add_edge(name, junction)
    return g


def test_a_round_on_a_floor_built_from_a_graph():
    floor = Floor.from_graph(grid_with_lanes(), PLACES, {"sw": "home"}, machines=MACHINES,
                             name="grid")
    assert sorted(floor.places) == sorted(PLACES) and set(floor.starts) == {"sw"}
    assert floor.places["in1"].approach_deg == 90.0
    for agvs in (1, 2, 3):
        r = fs.run_round(3, "RG", agvs, floor=floor)
        assert r.finished and r.score == r.max_score and r.collisions == 0 and r.deadlocks == 0


@pytest.mark.parametrize("change, message", [
    (lambda g, p: p.update({(1, 1): "parking"}), "must be a lane end"),
    (lambda g, p: g.nodes["in1"].update(pos=(0.5, 2.6)), "north, south, east or west"),
    (lambda g, p: g.nodes["out2"].pop("pos"), "no 'pos'"),
    (lambda g, p: p.update({"in1": "warehouse"}), "kind")])
def test_a_graph_that_is_no_floor_is_one_line(change, message):
    g, places = grid_with_lanes(), dict(PLACES)
    change(g, places)
    with pytest.raises(ConfigError, match=message) as err:
        Floor.from_graph(g, places, {"sw": "home"}, machines=MACHINES, name="grid")
    assert str(err.value).startswith("<graph 'grid'>") and "\n" not in str(err.value)
