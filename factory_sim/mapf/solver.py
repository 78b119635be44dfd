"""The one-shot solver: distance tables for the instance's goals, then the LaCAM search.

Planning time counts from here, tables included, as the field's solvers report it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .instance import Instance
from .lacam import search

SOLVER_NAME = "lacam-pibt"


@dataclass(frozen=True)
class Plan:
    """A solver's answer: one (x, y) per agent at each timestep from the starts to the goals
    (empty when unsolved), whether it proved that no solution exists, and the sum of the
    agents' start-goal distances (the lower bound on SOC) from the solver's tables."""

    solved: bool
    proved_unsolvable: bool
    timesteps: list[list[tuple[int, int]]]
    comp_time_ms: float
    nodes: int
    soc_lb: int


def solve(instance: Instance, time_limit_s: float, seed: int = 0) -> Plan:
    """Plan the instance within `time_limit_s` (tables included); `seed` breaks the ties."""
    began = time.perf_counter()
    graph = instance.graph
    rows = graph.distance_rows(list(instance.goals))
    dist = [rows[g] for g in instance.goals]
    left = time_limit_s - (time.perf_counter() - began)
    outcome = search(graph.neighbours, dist, graph.cells, list(instance.starts),
                     list(instance.goals), max(left, 0.0), np.random.default_rng(seed))
    timesteps = [[graph.xy(v) for v in config] for config in outcome.configurations]
    return Plan(bool(timesteps), outcome.proved_unsolvable, timesteps,
                (time.perf_counter() - began) * 1000.0, outcome.nodes,
                sum(d[s] for d, s in zip(dist, instance.starts, strict=True)))
