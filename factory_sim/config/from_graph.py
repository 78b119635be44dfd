"""A floor layout from a networkx graph a user already has, checked as a layout file is.

Every edge becomes a straight guide line between its nodes' positions. Places and start areas
are lane ends of the graph (nodes with one edge): a place's robot docks facing away from its
lane, a start area's robots enter facing along it, so those lanes run north, south, east or
west, as the field's do.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import networkx as nx

from factory_sim.geometry import HEADINGS_DEG, direction_deg

from .build import build
from .layout import LayoutConfig
from .yamlsafe import ConfigError, YamlMap


def layout_from_graph(graph: nx.Graph, places: Mapping, starts: Mapping[str, object], *,
                      machines: Iterable[Mapping] = (), pos: str = "pos",
                      name: str = "graph", dock_standoff_m: float = 0.11,
                      **options) -> LayoutConfig:
    """The layout of `graph`: node attribute `pos` gives (x, y) in metres; `places` maps lane
    ends to their kind (incoming, outgoing, machine_input, machine_output, parking); `starts`
    maps start area names to lane ends; `machines` are dicts of name, type, input and output
    (place nodes). Other keyword arguments are layout fields (`processing`, `walls`, ...)."""
    where = f"<graph {name!r}>"

    def xy(node) -> tuple[float, float]:
        try:
            x, y = graph.nodes[node][pos]
        except (KeyError, TypeError, ValueError):
            raise ConfigError(f"node {node!r} has no {pos!r} (x, y) attribute",
                              file=where) from None
        return float(x), float(y)

    def lane_heading(node, what: str, outward: bool) -> str:
        if node not in graph or graph.degree(node) != 1:
            raise ConfigError(f"{what}: node {node!r} must be a lane end (a node with one "
                              "edge)", file=where)
        (other,) = graph.neighbors(node)
        a, b = (xy(other), xy(node)) if outward else (xy(node), xy(other))
        angle = direction_deg(a, b) % 360.0
        for heading, deg in HEADINGS_DEG.items():
            if math.isclose(angle, deg, abs_tol=1e-6) or math.isclose(angle, deg + 360.0):
                return heading
        raise ConfigError(f"{what}: the lane of {node!r} runs at {angle:.1f} degrees; lanes "
                          "of places and start areas run north, south, east or west",
                          file=where)

    place_rows = []
    for node, kind in places.items():
        heading = lane_heading(node, f"places: {node}", outward=True)
        x, y = xy(node)
        reach = 0.0 if kind == "parking" else dock_standoff_m
        ux, uy = (round(math.cos(math.radians(HEADINGS_DEG[heading])), 12),
                  round(math.sin(math.radians(HEADINGS_DEG[heading])), 12))
        place_rows.append({"name": str(node), "kind": kind,
                           "part_at": [x + ux * reach, y + uy * reach], "approach": heading})
    start_rows = []
    for start, node in starts.items():
        heading = lane_heading(node, f"starts: {start}", outward=False)
        x, y = xy(node)
        start_rows.append({"name": start, "at": [x, y], "heading": heading,
                           "area_min": [x - dock_standoff_m, y - dock_standoff_m],
                           "area_max": [x + dock_standoff_m, y + dock_standoff_m]})
    lines = [{"name": f"{u}-{v}", "points": [list(xy(u)), list(xy(v))]} for u, v in graph.edges]
    data = {"name": name, "lines": lines, "places": place_rows, "starts": start_rows,
            "machines": [{**m, "input": str(m["input"]), "output": str(m["output"])}
                         for m in machines],
            "dock_standoff_m": dock_standoff_m, **options}
    tree = YamlMap(where, None)   # a tree of no file: errors name the graph instead
    tree.update(data)
    tree.lines.update(dict.fromkeys(data))
    return build(LayoutConfig, tree)
