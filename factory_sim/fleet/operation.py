"""One floor-level run: the clock, the plant, the router, the traffic manager and K AGVs.

The same wiring serves a competition round and a factory shift; what differs (the parts, when
the run ends, what is reported) lives in the callers.
"""

from __future__ import annotations

import math

import numpy as np
import simpy

from factory_sim.config.layout import DelayConfig
from factory_sim.config.robot import AgvConfig
from factory_sim.fleet.agv import Agv
from factory_sim.fleet.dispatch import DISPATCH_POLICIES, Job, open_jobs
from factory_sim.fleet.traffic import TRAFFIC_POLICIES
from factory_sim.floor import Floor
from factory_sim.parts import PartType
from factory_sim.plant import Part, Plant
from factory_sim.routing import Router, router_for

_NOWHERE: frozenset[str] = frozenset()   # what the others occupy when there are no others


class SeededGenerator:
    """A run's `numpy.random.Generator`, made from its seed when the run first draws a number.

    Making one takes about as long as simulating a tenth of a competition round, and a round
    with its boxes given and fixed machine delays draws nothing. The numbers drawn are those of
    `numpy.random.default_rng(seed)`.
    """

    def __init__(self, seed: int):
        self._seed = seed
        self._rng: np.random.Generator | None = None

    def __getattr__(self, name: str):
        if name.startswith("_"):   # not the generator's (and missing while being unpickled)
            raise AttributeError(name)
        if self._rng is None:
            self._rng = np.random.default_rng(self._seed)
        return getattr(self._rng, name)


class FleetRun:
    """A fleet of AGVs working one floor on one simpy clock."""

    def __init__(self, floor: Floor, agv: AgvConfig, n_agvs: int, start: str,
                 rng: np.random.Generator | SeededGenerator, possible_types: tuple[PartType, ...],
                 delay: DelayConfig, dispatch: str = "nearest", traffic: str = "windows",
                 headway_s: float = 0.5, env: simpy.Environment | None = None,
                 router: Router | None = None):
        self.env = env or simpy.Environment()   # a caller's clock lets other levels share it
        self.floor, self.agv, self.rng = floor, agv, rng
        self.log: list[tuple] = []   # records as `results.RECORD_FIELDS` lays them out
        self.plant = Plant(self.env, floor, rng, self.log, delay, possible_types)
        self.router = router or router_for(floor, agv)
        # a lone AGV meets nobody: every policy grants its routes at once, so book nothing
        policy = TRAFFIC_POLICIES["none" if n_agvs == 1 else traffic]
        start_node = floor.starts[start].node
        self.traffic = policy(self.env, floor, self.router, agv, start_node, headway_s)
        self.dispatcher = DISPATCH_POLICIES[dispatch](self.router)
        self.blocked: set[int] = set()   # AGVs whose route cannot be booked at any time yet
        self.agvs = [Agv(i, self, start_node) for i in range(n_agvs)]
        for vehicle in self.agvs:
            self.env.process(vehicle.process())

    def assign(self, agv: Agv) -> Job | None:
        """Give an idle AGV its next job, claiming its source (and destination, if known)."""
        occupied = ({a.node for a in self.agvs if a is not agv and a.node is not None}
                    if len(self.agvs) > 1 else _NOWHERE)
        jobs = open_jobs(self.plant, occupied)
        if not jobs:
            return None
        at = agv.node or agv.start_node
        source, dests = jobs[self.dispatcher.pick_job(at, jobs) if len(jobs) > 1 else 0]
        self.plant.claims[source] = agv.id
        dest = None
        if dests:
            dest = self._destination(source, dests)
            self._book(agv, self.plant.contents[source], dest)
        return Job(source, dest)

    def book_destination(self, agv: Agv, at: str, part: Part) -> str | None:
        """Once a part's type is read: book where it goes, or None if nowhere is free."""
        dests = self.plant.free_destinations(part.type)
        if not dests:
            return None
        dest = self._destination(at, dests)
        self._book(agv, part, dest)
        return dest

    def _destination(self, at: str, dests: list[str]) -> str:
        """The dispatcher's choice among free destinations; the only one needs no choosing."""
        return self.dispatcher.pick_destination(at, dests) if len(dests) > 1 else dests[0]

    def release(self, place: str) -> None:
        self.plant.claims.pop(place, None)

    def _book(self, agv: Agv, part: Part, dest: str) -> None:
        self.plant.book(part, dest)
        self.plant.claims[dest] = agv.id

    def run_until(self, done: simpy.Event, limit_s: float) -> bool:
        """Run the clock until `done` fires or `limit_s`; False if the run stalled.

        A stall (work remains, yet nothing at all is scheduled) is the deadlock a fleet must
        never reach; the caller reports it.
        """
        limit = self.env.timeout(limit_s)
        limit.callbacks.append(lambda _: None if done.triggered else done.succeed())
        self.env.run(until=done)
        return limit.processed is False or self.env.peek() != math.inf
