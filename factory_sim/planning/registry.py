"""Planners chosen by name (in YAML or on the command line): a new planner is one registry line."""

from __future__ import annotations

from typing import Protocol

from factory_sim.planning.astar import astar, wastar
from factory_sim.planning.result import PlanResult
from factory_sim.planning.rrtstar import rrtstar
from factory_sim.registry import Registry


class Planner(Protocol):
    """What a planner is: grid (True = blocked), start and goal cells, options -> PlanResult."""

    def __call__(self, grid, start, goal, **options) -> PlanResult: ...


PLANNERS: Registry[Planner] = Registry("planner")
PLANNERS.register("astar", astar)
PLANNERS.register("wastar", wastar)
PLANNERS.register("rrtstar", rrtstar)


def plan(planner: str | Planner, grid, start, goal, **options) -> PlanResult:
    """Run `planner`, a registered planner's name or a planner itself; an unknown name is a
    one-line ConfigError."""
    return PLANNERS.resolve(planner)(grid, start, goal, **options)
