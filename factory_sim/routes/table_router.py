"""The route tables driving the graph-level AGV: the firmware's routes, in the fleet.

The tables hold every move between two places (`build_tables(every_move=True)`: the round's
moves the firmware carries, and those a fleet's dispatcher may also ask for). Each is driven
along the nodes its actions walk on the floor graph, as the firmware would drive it, instead of
the router's own search; so its event log equals the router's wherever the two agree, which the
walker check demands of every table. A move the tables do not hold (a floor's node that is no
place) falls back to the router and is named in `unlisted`, so a test can insist there are none.
"""

from __future__ import annotations

from factory_sim.config.robot import AgvConfig
from factory_sim.floor import Floor
from factory_sim.routing import Route, Router

from .tables import build_tables
from .walker import walk


class TableRouter(Router):
    """A router whose routes are the walks of the tables from start area `start`."""

    def __init__(self, floor: Floor, agv: AgvConfig, start: str) -> None:
        super().__init__(floor, agv)
        tables = build_tables(floor, agv, start, every_move=True)
        self._walks = {(e.source, e.dest): walk(floor, e.source, tables.heading_at(e.source),
                                                e.actions).nodes
                       for e in tables.routes}
        self.unlisted: set[tuple[str, str]] = set()

    def route(self, src: str, dst: str) -> Route:
        nodes = self._walks.get((src, dst))
        if nodes is None and src != dst:
            self.unlisted.add((src, dst))
        if nodes is None:
            return super().route(src, dst)
        return self._timed(nodes)


def table_router_for(floor: Floor, agv: AgvConfig, start: str) -> TableRouter:
    """The shared table router of a floor, robot type and start area (tables are immutable)."""
    return floor.derived(("table router", agv, start), lambda: TableRouter(floor, agv, start))
