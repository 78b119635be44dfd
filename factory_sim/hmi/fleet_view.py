"""The scenario's AGVs for the browser: where the session's own fleet stands, frame by frame.

The fleet is the patrol's (`missions.patrol_fleet.PatrolFleet`, a `FloorModel` on the session's
clock, seeded as `run_patrol` seeds it): it works while the AMR patrols and stops where it is
at the alarm, when its bodies become obstacles the AMR maps and goes round. Where each AGV
stands is read from the records its event log gained since the last frame, so a frame costs the
same an hour into the run as at its start.
"""

from __future__ import annotations

import math
from collections import deque

from factory_sim.fleet.body import AgvBody
from factory_sim.geometry import direction_deg
from factory_sim.missions.patrol_fleet import PatrolFleet


class FleetView:
    """The AGVs of a patrol's fleet as the page draws them."""

    def __init__(self, fleet: PatrolFleet) -> None:
        self.fleet = fleet
        self.body = AgvBody.of(self.fleet.run.agv)
        self._read = 0
        ids = [a.id for a in self.fleet.run.agvs]
        self._events: dict[int, deque] = {a: deque() for a in ids}
        self._pose: dict[int, tuple[float, float, float] | None] = dict.fromkeys(ids)

    def drawing(self) -> dict:
        """What does not change: the guide lines the AGVs follow and how many there are."""
        layout = self.fleet.floor.layout
        return {"lines": [[list(p) for p in line.points] for line in layout.lines],
                "agvs": len(self._events), "stop_on_alarm": self.fleet.stop_on_alarm}

    def frame(self) -> dict:
        """The fleet now: each AGV's body corners (null while off the floor), parts delivered,
        and when it stopped (null while it works)."""
        fleet = self.fleet
        now = fleet.run.env.now if fleet.stopped_at is None else fleet.stopped_at
        self._take_new_records()
        bodies = []
        for agv in self._events:
            pose = self._pose_at(agv, now)
            bodies.append(None if pose is None else
                          [round(float(v), 3) for v in self.body.corners(*pose).ravel()])
        return {"bodies": bodies, "delivered": fleet.run.plant.in_outgoing,
                "stopped_at": None if fleet.stopped_at is None else round(fleet.stopped_at, 3)}

    def _take_new_records(self) -> None:
        log = self.fleet.run.log
        for r in log[self._read:]:
            if r[1] in ("enter", "exit", "move"):
                self._events[r[2]].append(r)
        self._read = len(log)

    def _pose_at(self, agv: int, t: float):
        """Where `agv` is at `t`: its events up to the last one begun by `t` are settled, and a
        move under way is interpolated (an AGV logs its moves in the order it makes them)."""
        events = self._events[agv]
        while events and events[0][0] <= t and (events[0][1] != "move" or (
                len(events) > 1 and events[1][0] <= t)):
            self._settle(agv, events.popleft())
        if events and events[0][0] <= t:   # a move begun and not yet followed by another
            _, _, _, node, to, until = events[0]
            (x0, y0), (x1, y1) = self.fleet.floor.pos[node], self.fleet.floor.pos[to]
            s = 1.0 if until <= events[0][0] else min(1.0, (t - events[0][0]) /
                                                      (until - events[0][0]))
            return x0 + s * (x1 - x0), y0 + s * (y1 - y0), _heading((x0, y0), (x1, y1))
        return self._pose[agv]

    def _settle(self, agv: int, r: tuple) -> None:
        pos = self.fleet.floor.pos
        if r[1] == "enter":
            self._pose[agv] = (*pos[r[3]], 0.0)
        elif r[1] == "exit":
            self._pose[agv] = None
        else:
            self._pose[agv] = (*pos[r[4]], _heading(pos[r[3]], pos[r[4]]))


def _heading(a, b) -> float:
    return math.radians(direction_deg(a, b))
