"""A floor of one's own, built in code from a networkx graph, and the competition's rounds on it.

    python examples/06_floor_from_a_graph.py

The guide lines are a 5 x 3 grid, 1 m apart. Lanes of 0.6 m lead off it to four incoming
slots (north), four outgoing slots (south), machine A (west in, east out), machine B, and a start
area (west). Every edge becomes a straight guide line; the places are lane ends.
"""

import networkx as nx

import factory_sim as fs

#: lane end -> (where it is, the grid junction its lane leaves)
LANES = {
    "in1": ((0, 2.6), (0, 2)), "in2": ((1, 2.6), (1, 2)), "in3": ((2, 2.6), (2, 2)),
    "in4": ((3, 2.6), (3, 2)), "out1": ((1, -0.6), (1, 0)), "out2": ((2, -0.6), (2, 0)),
    "out3": ((3, -0.6), (3, 0)), "out4": ((4, -0.6), (4, 0)),
    "a_in": ((-0.6, 1), (0, 1)), "a_out": ((4.6, 1), (4, 1)),
    "b_in": ((-0.6, 0), (0, 0)), "b_out": ((4.6, 2), (4, 2)), "home": ((-0.6, 2), (0, 2)),
}
PLACES = {"in1": "incoming", "in2": "incoming", "in3": "incoming", "in4": "incoming",
          "out1": "outgoing", "out2": "outgoing", "out3": "outgoing", "out4": "outgoing",
          "a_in": "machine_input",
          "a_out": "machine_output", "b_in": "machine_input", "b_out": "machine_output"}
MACHINES = [{"name": "A", "type": "A", "input": "a_in", "output": "a_out"},
            {"name": "B", "type": "B", "input": "b_in", "output": "b_out"}]


def workshop() -> nx.Graph:
    graph = nx.grid_2d_graph(5, 3)
    nx.set_node_attributes(graph, {n: (float(n[0]), float(n[1])) for n in graph}, "pos")
    for name, (at, junction) in LANES.items():
        graph.add_node(name, pos=at)
        graph.add_edge(name, junction)
    return graph


def main() -> None:
    floor = fs.Floor.from_graph(workshop(), PLACES, {"west": "home"}, machines=MACHINES,
                                name="workshop")
    print(f"{len(floor.graph)} nodes, {floor.graph.number_of_edges()} edges, "
          f"{len(floor.places)} places")
    for round_no in (1, 2, 3):
        for agvs in (1, 2):
            r = fs.run_round(round_no, agvs=agvs, start="west", seed=4, floor=floor)
            print(f"round {round_no} {r.boxes}, {agvs} AGV: score {r.score}/{r.max_score} in "
                  f"{r.time_s:.1f} s, collisions {r.collisions}, deadlocks {r.deadlocks}")
            assert r.finished and r.collisions == r.deadlocks == 0


if __name__ == "__main__":
    main()
