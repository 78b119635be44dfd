"""A factory shift: a fleet works a large floor for hours with parts arriving continuously.

The stress case for the traffic manager: 10-20 AGVs, several machines of each type, two incoming
and two outgoing warehouses. Reports throughput, each AGV's utilisation and waiting time.
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import itemgetter

import simpy

from factory_sim.audit import body_overlaps, part_violations
from factory_sim.config.layout import SupplyConfig
from factory_sim.config.robot import AgvConfig
from factory_sim.config.shipped import agv_for_layout, load_layout
from factory_sim.errors import FactorySimError
from factory_sim.fleet.model import FloorModel
from factory_sim.floor import Floor
from factory_sim.parts import PartType
from factory_sim.results import EventLog, RunResult

DEFAULT_LAYOUT = "factory_grid.yaml"
DEFAULT_AGV = "factory_agv.yaml"


class ShiftError(FactorySimError, ValueError):
    """A shift asked for with options that cannot run."""


@dataclass(frozen=True)
class ShiftResult(RunResult):
    """What a shift produced, and how hard each AGV worked for it."""

    layout: str
    agvs: int
    hours: float
    seed: int
    delivered: int
    throughput_per_h: float
    utilisation: tuple[float, ...]
    waiting_s: tuple[float, ...]
    distance_m: tuple[float, ...]
    parts_in_system: int
    collisions: int
    deadlocks: int
    part_errors: tuple[str, ...]


def start_shift(floor: Floor, robot: AgvConfig | str | None, agvs: int, start: str, seed: int,
                dispatch: str = "nearest", traffic: str = "windows",
                env: simpy.Environment | None = None) -> FloorModel:
    """A fleet ready to work `floor` with parts arriving continuously, on `env` (a clock of
    its own at zero by default)."""
    if start not in floor.starts:
        raise ShiftError(f"start: {start!r} is not a start area of this layout "
                         f"(use {' or '.join(floor.starts)})")
    agv_cfg = (robot if isinstance(robot, AgvConfig)
               else agv_for_layout(floor.layout, floor.source, robot, DEFAULT_AGV))
    types = (PartType.RAW, PartType.SEMI, PartType.PROCESSED)
    run = FloorModel(floor, agvs, agv_cfg, start, seed=seed, part_types=types,
                     dispatch=dispatch, traffic=traffic, env=env)
    run.plant.run_continuously(floor.layout.supply or SupplyConfig())
    for place in floor.places_of_kind("incoming"):
        run.plant.add_part(types[int(run.rng.integers(3))], place.name)
    return run


def run_shift(agvs: int = 20, hours: float = 8.0, seed: int = 0, layout=DEFAULT_LAYOUT,
              robot: AgvConfig | str | None = None, start: str = "sw",
              dispatch: str = "nearest", traffic: str = "windows",
              floor: Floor | None = None, audit: bool = True) -> ShiftResult:
    """Run one shift. `audit=False` skips the event-log checks (collisions are then -1)."""
    if isinstance(agvs, bool) or not isinstance(agvs, int) or agvs < 1:
        raise ShiftError(f"agvs: need at least one AGV, got {agvs}")
    if not hours > 0:
        raise ShiftError(f"hours: must be > 0, got {hours}")
    if floor is None:
        cfg, source = load_layout(layout)
        floor = Floor(cfg, source)
    run = start_shift(floor, robot, agvs, start, seed, dispatch, traffic)
    limit = hours * 3600.0
    run.run_until(run.env.event(), limit)
    log = sorted(run.log, key=itemgetter(0))
    delivered = run.plant.in_outgoing
    in_system = sum(1 for p in run.plant.parts if p.place is not None
                    and floor.places[p.place].kind != "outgoing")
    in_system += sum(1 for a in run.agvs if a.carrying is not None)
    return ShiftResult(
        layout=floor.source, agvs=agvs, hours=hours, seed=seed, delivered=delivered,
        throughput_per_h=delivered / hours,
        utilisation=tuple(min(1.0, a.busy_s / limit) for a in run.agvs),
        waiting_s=tuple(a.wait_s for a in run.agvs),
        distance_m=tuple(a.distance_m for a in run.agvs), parts_in_system=in_system,
        collisions=body_overlaps(log, floor, run.agv, run.env.now) if audit else -1,
        deadlocks=run.deadlocks(), part_errors=tuple(part_violations(log)) if audit else (),
        event_log=EventLog(log))
