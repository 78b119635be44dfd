"""Traffic management: who may be on which node and edge, and when.

Policy `windows` (the default) is time-windowed reservation. A route's timing is fixed once the
AGV leaves (see `routing`), so before leaving a lane end the AGV books every node and edge of its
route for the exact interval it will hold it, choosing the earliest departure at which no window
overlaps anyone else's. Between routes an AGV stands at a lane end (a dock or a start area, never
a junction) holding only that node, open-ended. Two facts make this deadlock-free: a granted
route never waits midway, so every finite window ends; and no route passes through a lane end,
so an AGV standing still blocks only its own dock, which the dispatcher gives to nobody else
(or, if it is idle, sends it away first). Waiting is therefore only ever for windows that end.

Policy `none` reserves nothing: it exists to show that the audit catches collisions, and a
fleet of one AGV uses it whatever the policy asked, since an AGV's windows never conflict with
its own.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Protocol

import simpy

from factory_sim.routing import Route

INF = math.inf
Resource = str | tuple[str, str]


def edge_key(u: str, v: str) -> tuple[str, str]:
    """An undirected edge as a resource: travelling u->v and v->u use the same lane."""
    return (u, v) if u < v else (v, u)


@cache
def route_windows(route: Route, ends_open: bool) -> tuple[tuple[Resource, float, float], ...]:
    """Every node and edge of a route with the interval it is held, relative to departure.

    A node is held from arrival until the robot reaches the next node; an edge from departure
    from its first node until arrival at its second; the final node open-ended unless the robot
    leaves the field there.
    """
    nodes, arrive, depart = route.nodes, route.arrive_s, route.depart_s
    windows: list[tuple[Resource, float, float]] = []
    for i in range(len(nodes) - 1):
        windows.append((nodes[i], arrive[i], arrive[i + 1]))
        windows.append((edge_key(nodes[i], nodes[i + 1]), depart[i], arrive[i + 1]))
    windows.append((nodes[-1], arrive[-1], INF if ends_open else arrive[-1]))
    return tuple(windows)


class TrafficPolicy(Protocol):
    """What an AGV asks of the traffic manager."""

    changed: simpy.Event

    def request(self, agv: int, route: Route, now: float, ends_open: bool) -> float | None:
        """Book `route` at the earliest safe departure >= now; None if blocked indefinitely."""


class WindowTraffic:
    """Time-windowed reservations of nodes and edges.

    Each AGV's latest route is entered in the table only when another AGV asks for a route, as
    only others' windows can conflict with a request. A route whose windows are all over by its
    AGV's next request (the usual case: a pick or drop comes between) is never entered at all.
    """

    def __init__(self, env: simpy.Environment, headway_s: float = 0.5):
        self.env = env
        self.headway_s = headway_s
        self.table: dict[Resource, list[tuple]] = {}  # resource -> [(start, end, agv), ...]
        self.standing: dict[int, tuple] = {}           # agv -> (node, its open-ended window)
        self.latest: dict[int, tuple] = {}   # agv -> (route, windows, asked, start), not entered
        self.changed = env.event()

    def request(self, agv: int, route: Route, now: float, ends_open: bool) -> float | None:
        latest = self.latest
        if len(latest) > 1 or agv not in latest:   # others' routes are not in the table yet
            for other in [a for a in latest if a != agv]:
                self._enter(other, latest.pop(other), now)
        windows = route_windows(route, ends_open)
        # with nothing entered, nobody else holds anything
        start = self._earliest(agv, windows, now) if self.table else now
        if start is None:
            return None
        standing = self.standing.pop(agv, None)
        if standing is not None:
            self.table[standing[0]].remove(standing[1])
        previous = latest.pop(agv, None)
        if previous is not None:
            self._leave(agv, previous, now)
        latest[agv] = (route, windows, now, start)
        if self.changed.callbacks:
            event, self.changed = self.changed, self.env.event()
            event.succeed()
        return start

    def _leave(self, agv: int, booking: tuple, now: float) -> None:
        """`agv`, granted a new route, gives up the end of `booking`, its previous route, which
        nobody has entered yet; what else of that route is not over goes into the table now."""
        route, windows, asked, start = booking
        if start + route.duration_s + self.headway_s > now:   # its last finite window's end
            if windows[-1][2] == INF:
                windows = windows[:-1]
            if windows:
                self._enter(agv, (route, windows, asked, start), now)

    def _enter(self, agv: int, booking: tuple, now: float) -> None:
        """Put the windows of a route granted at `asked` to leave at `start` in the table."""
        route, windows, asked, start = booking
        h, table, first = self.headway_s, self.table, route.nodes[0]
        for res, a, b in windows:   # the start node is held from the request, not from departure
            window = (asked if res == first else start + a, start + b + h, agv)
            held = table.get(res)
            if held is None:
                table[res] = [window]
                continue
            if len(held) > 3:
                held[:] = [w for w in held if w[1] > now]   # forget windows that are over
            held.append(window)
        if windows[-1][2] == INF:
            self.standing[agv] = (route.nodes[-1], window)

    def _earliest(self, agv: int, windows, now: float) -> float | None:
        """The earliest t >= now at which none of `windows`, shifted by t, meets another's."""
        table, h = self.table, self.headway_s
        forbidden = []
        for res, a, b in windows:
            for c, d, other in table.get(res, ()):
                if other != agv and d - a > now:
                    forbidden.append((c - (b + h), d - a))
        if not forbidden:
            return now   # no window of anyone else's can meet these
        t = now
        for lo, hi in sorted(forbidden):
            if lo >= t:
                break
            t = max(t, hi)
        return None if t == INF else t


class NoTraffic:
    """No reservations at all: every route leaves at once."""

    def __init__(self, env: simpy.Environment, headway_s: float = 0.0):
        self.changed = env.event()

    def request(self, agv: int, route: Route, now: float, ends_open: bool) -> float:
        return now


TRAFFIC_POLICIES = {"windows": WindowTraffic, "none": NoTraffic}
