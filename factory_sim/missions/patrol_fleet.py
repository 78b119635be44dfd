"""AGVs on the patrol's clock: a fleet works the hall's guide lines while the AMR patrols, and
stops where it is when the AMR raises the leak alarm (the factory's emergency stop).

The fleet is the shift's (`shift.start_shift`: parts arriving continuously, the time-windowed
traffic manager), a `FloorModel` on the patrol's own simpy environment. An AGV halfway along
an edge when the fleet stops stays there; its pose is read from the event log, and from then
on its body is an obstacle of the AMR's world: its LIDAR sees it, its map and planner go round
it, and touching it is a collision. AGVs that keep working through the search are not seen.
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import itemgetter
from pathlib import Path

import simpy

from factory_sim.audit import body_overlaps
from factory_sim.config.scenario import FleetConfig, ObstacleConfig
from factory_sim.config.shipped import load_layout
from factory_sim.fleet.body import AgvBody
from factory_sim.floor import Floor
from factory_sim.replay import Replay
from factory_sim.results import EventLog
from factory_sim.shift import start_shift


@dataclass(frozen=True)
class FleetOutcome:
    """What the fleet did by the time it stopped (or the patrol ended)."""

    layout: str
    agvs: int
    stop_on_alarm: bool
    stopped_at_s: float | None
    until_s: float
    delivered: int
    collisions: int
    positions: tuple[tuple[float, float] | None, ...]
    #: the bodies of the AGVs standing on the floor once the fleet stopped, as obstacles
    footprints: tuple[ObstacleConfig, ...]
    floor: Floor
    event_log: EventLog

    def to_dict(self) -> dict:
        return {"layout": Path(self.layout).name, "agvs": self.agvs,
                "stop_on_alarm": self.stop_on_alarm,
                "stopped_at_s": None if self.stopped_at_s is None else round(self.stopped_at_s, 3),
                "delivered": self.delivered, "collisions": self.collisions,
                "positions": [None if p is None else [round(p[0], 3), round(p[1], 3)]
                              for p in self.positions]}


class PatrolFleet:
    """The fleet of a scenario's `fleet:` section on `env`; its layout is looked for beside the
    scenario file first, then among the shipped layouts."""

    def __init__(self, config: FleetConfig, seed: int, scenario_source: str,
                 env: simpy.Environment, stop_on_alarm: bool | None = None) -> None:
        local = Path(scenario_source).parent / config.layout
        cfg, source = load_layout(local if local.is_file() else config.layout)
        self.floor = Floor(cfg, source)
        self.config = config
        self.stop_on_alarm = config.stop_on_alarm if stop_on_alarm is None else stop_on_alarm
        self.run = start_shift(self.floor, config.robot, config.agvs, config.start, seed,
                               config.dispatch, env=env)

    @property
    def stopped_at(self) -> float | None:
        return self.run.halted_at

    def alarm(self) -> tuple[ObstacleConfig, ...]:
        """The leak alarm, now: every AGV stops where it is, if the fleet stops on alarms.
        Returns the bodies of the AGVs now standing on the floor (none if they keep working)."""
        if not self.stop_on_alarm:
            return ()
        self.run.halt()
        return self._replay(self.run.halted_at)[1]

    def _replay(self, until: float) -> tuple[EventLog, tuple[ObstacleConfig, ...], Replay]:
        """The log up to `until`, the footprints of the AGVs stopped there, and its replay."""
        # An AGV logs a move when it plans it, possibly to start a little later: what would
        # have begun after the clock stopped did not happen.
        log = EventLog(sorted((r for r in self.run.log if r[0] <= until), key=itemgetter(0)))
        replay = Replay(list(log), self.floor)
        footprints = ()
        if self.stopped_at is not None:
            body = AgvBody.of(self.run.agv)
            poses = [replay.agv_pose(a.id, until) for a in self.run.agvs]
            footprints = tuple(
                ObstacleConfig(name=f"agv_{k}", kind="polygon",
                               points=tuple(map(tuple, body.corners(*pose).tolist())))
                for k, pose in enumerate(poses) if pose is not None)
        return log, footprints, replay

    def outcome(self) -> FleetOutcome:
        """The fleet now, or where it stopped."""
        until = self.run.env.now if self.stopped_at is None else self.stopped_at
        log, footprints, replay = self._replay(until)
        return FleetOutcome(
            layout=self.floor.source, agvs=self.config.agvs,
            stop_on_alarm=self.stop_on_alarm, stopped_at_s=self.stopped_at,
            until_s=until, delivered=self.run.plant.in_outgoing,
            collisions=body_overlaps(log.records, self.floor, self.run.agv, until),
            positions=tuple(replay.agv_at(a.id, until) for a in self.run.agvs),
            footprints=footprints,
            floor=self.floor, event_log=log)
