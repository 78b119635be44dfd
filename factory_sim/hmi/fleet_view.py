"""The scenario's AGVs for the browser: the fleet of its `fleet:` section, on the session's clock.

It is the patrol's own fleet (`missions.fleet_clock.SharedFleet`, seeded as `run_patrol` seeds
it), advanced to the session's time before each frame and stopped where it is when the session
raises the alarm, if the fleet stops on alarms. Where each AGV stands is read from the records
its event log gained since the last frame, so a frame costs the same an hour into the run as at
its start. The AGVs are shown only: the session's AMR does not see them (as in `run_patrol`
before the alarm), and after the alarm it does not yet go round the stopped ones.
"""

from __future__ import annotations

import math
from collections import deque

from factory_sim.config.scenario import ScenarioConfig
from factory_sim.fleet.body import AgvBody
from factory_sim.geometry import direction_deg
from factory_sim.missions.fleet_clock import SharedFleet


class FleetView:
    """The AGVs of `scenario`'s fleet (its layout looked for beside `source`), seeded `seed`."""

    def __init__(self, scenario: ScenarioConfig, source: str, seed: int) -> None:
        self.fleet = SharedFleet(scenario.fleet, seed, source)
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

    def frame(self, t: float, alarm: bool) -> dict:
        """The fleet at the session's time `t`: each AGV's body corners (null while off the
        floor), parts delivered, and when it stopped (null while it works)."""
        fleet = self.fleet
        if alarm and fleet.stop_on_alarm and fleet.stopped_at is None:
            fleet.alarm(t)
        else:
            fleet.advance(t)
        now = min(t, fleet.run.env.now)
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
