"""A one-shot MAPF instance: a grid map and the first N agents of a scenario, checked as a whole.

The reader checks each file on its own; this checks what only the two together can show (a
start on a wall, two agents on one cell, a goal walled off from its start), so that the solver
is only ever given an instance it can be asked to solve.
"""

from __future__ import annotations

from dataclasses import dataclass

from factory_sim.limits import MAX_MAPF_TABLE_ENTRIES

from .grid import GridGraph
from .movingai import GridMap, MapfError, ScenarioEntry, read_map, read_scenario


@dataclass(frozen=True)
class Instance:
    """The map, its graph, and each agent's start and goal cell, in scenario order."""

    grid: GridMap
    graph: GridGraph
    scenario_file: str
    agents: tuple[ScenarioEntry, ...]
    starts: tuple[int, ...]
    goals: tuple[int, ...]


def load_instance(map_file: str, scenario_file: str, agents: int) -> Instance:
    """Read both files and check the first `agents` agents of the scenario against the map."""
    grid = read_map(map_file)
    entries = read_scenario(scenario_file, agents)
    graph = GridGraph(grid.free)
    starts, goals = check_agents(grid, graph, scenario_file, entries)
    return Instance(grid, graph, scenario_file, tuple(entries), starts, goals)


def check_agents(grid: GridMap, graph: GridGraph, file: str,
                 entries: list[ScenarioEntry]) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The agents' start and goal cells, once each is on a free cell of the map, no two share
    a start or a goal, and each goal can be reached from its start."""
    starts, goals = [], []
    first_at: dict[str, dict[int, int]] = {"start": {}, "goal": {}}
    for e in entries:
        if (e.width, e.height) != (grid.width, grid.height):
            raise MapfError(f"the scenario's map is {e.width} x {e.height}, the map "
                            f"{grid.file} is {grid.width} x {grid.height}", file=file,
                            line=e.line)
        for what, (x, y), cells in (("start", e.start, starts), ("goal", e.goal, goals)):
            if not (x < grid.width and y < grid.height):
                raise MapfError(f"{what} ({x},{y}) is off the {grid.width} x {grid.height} map",
                                file=file, line=e.line)
            if not grid.free[y, x]:
                raise MapfError(f"{what} ({x},{y}) is on a blocked cell", file=file,
                                line=e.line)
            cell = graph.cell((x, y))
            if (other := first_at[what].setdefault(cell, e.line)) != e.line:
                raise MapfError(f"{what} ({x},{y}) is also the {what} of the agent on line "
                                f"{other}", file=file, line=e.line)
            cells.append(cell)
        if graph.component[starts[-1]] != graph.component[goals[-1]]:
            raise MapfError(f"goal ({e.goal[0]},{e.goal[1]}) cannot be reached from start "
                            f"({e.start[0]},{e.start[1]}): no "
                            "path of free cells joins them", file=file, line=e.line)
    entries_needed = len(set(goals)) * graph.cells
    if entries_needed > MAX_MAPF_TABLE_ENTRIES:
        raise MapfError(f"{len(set(goals)):,} goals on a map of {graph.cells:,} cells need "
                        f"{entries_needed:,} distance entries, more than "
                        f"MAX_MAPF_TABLE_ENTRIES = {MAX_MAPF_TABLE_ENTRIES:,}", file=file)
    return tuple(starts), tuple(goals)
