"""An independent check of a MAPF solution, and its costs.

It shares no code with the solver (it builds its own graph and distances from the map's free
mask), so a bug in the solver's graph, step or bookkeeping cannot hide itself here. It checks
what the field's validators check: the first timestep is the starts and the last the goals,
every move is to a 4-neighbour or a wait, on a free cell, and no two agents share a cell (vertex
conflict) or trade cells (swap, an edge conflict) at any timestep.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from factory_sim.errors import FactorySimError


class InvalidSolution(FactorySimError, ValueError):
    """A solution that breaks a rule of the problem; the message names the timestep and agents."""


@dataclass(frozen=True)
class SolutionCosts:
    """SOC: per agent, the timestep from which it stays at its goal, summed. Makespan: the
    largest of those. soc_lb: the sum of each agent's start-goal distance, which no solution
    can beat."""

    soc: int
    soc_lb: int
    makespan: int


def check_solution(free: np.ndarray, starts, goals, timesteps) -> SolutionCosts:
    """Check `timesteps` (per timestep, an (x, y) per agent) on the map `free[y, x]`; an
    `InvalidSolution` names the first rule broken."""
    starts = np.asarray(starts, dtype=np.int64).reshape(-1, 2)
    goals = np.asarray(goals, dtype=np.int64).reshape(-1, 2)
    n = len(starts)
    if not timesteps:
        raise InvalidSolution("the solution has no timesteps")
    if any(len(row) != n for row in timesteps):
        t = next(t for t, row in enumerate(timesteps) if len(row) != n)
        raise InvalidSolution(f"timestep {t}: {len(timesteps[t])} positions for {n} agents")
    path = np.asarray(timesteps, dtype=np.int64).reshape(len(timesteps), n, 2)   # t, agent, xy
    _check_ends(path, starts, goals)
    _check_cells(path, free)
    _check_moves(path)
    cell = path[:, :, 1] * free.shape[1] + path[:, :, 0]
    _check_vertex_conflicts(cell, path)
    _check_swaps(cell, path)
    away = np.any(path != goals[None], axis=2)                       # t, agent: not at goal
    last_away = np.where(away.any(axis=0), len(path) - np.argmax(away[::-1], axis=0), 0)
    return SolutionCosts(int(last_away.sum()), _distance_sum(free, starts, goals),
                         int(last_away.max(initial=0)))


def _xy(p) -> str:
    return f"({p[0]},{p[1]})"


def _check_ends(path, starts, goals) -> None:
    for t, want, what in ((0, starts, "start"), (len(path) - 1, goals, "goal")):
        wrong = np.flatnonzero(np.any(path[t] != want, axis=1))
        if wrong.size:
            i = wrong[0]
            raise InvalidSolution(f"timestep {t}: agent {i} is at {_xy(path[t, i])}, its "
                                  f"{what} is {_xy(want[i])}")


def _check_cells(path, free) -> None:
    h, w = free.shape
    x, y = path[:, :, 0], path[:, :, 1]
    off = (x < 0) | (x >= w) | (y < 0) | (y >= h)
    if off.any():
        t, i = np.argwhere(off)[0]
        raise InvalidSolution(f"timestep {t}: agent {i} at {_xy(path[t, i])} is off the "
                              f"{w} x {h} map")
    blocked = ~free[y, x]
    if blocked.any():
        t, i = np.argwhere(blocked)[0]
        raise InvalidSolution(f"timestep {t}: agent {i} at {_xy(path[t, i])} is on a blocked "
                              "cell")


def _check_moves(path) -> None:
    step = np.abs(np.diff(path, axis=0)).sum(axis=2)
    if (step > 1).any():
        t, i = np.argwhere(step > 1)[0]
        raise InvalidSolution(f"timestep {t + 1}: agent {i} jumps from {_xy(path[t, i])} to "
                              f"{_xy(path[t + 1, i])}, not a 4-neighbour")


def _check_vertex_conflicts(cell, path) -> None:
    ordered = np.sort(cell, axis=1)
    same = ordered[:, 1:] == ordered[:, :-1]
    if same.any():
        t, k = np.argwhere(same)[0]
        a, b = np.flatnonzero(cell[t] == ordered[t, k])[:2]
        raise InvalidSolution(f"timestep {t}: agents {a} and {b} are both at "
                              f"{_xy(path[t, a])} (vertex conflict)")


def _check_swaps(cell, path) -> None:
    before, after = cell[:-1], cell[1:]
    for t in np.flatnonzero((before != after).any(axis=1)):
        where = {c: i for i, c in enumerate(before[t].tolist())}
        for i, (u, v) in enumerate(zip(before[t].tolist(), after[t].tolist(), strict=True)):
            j = where.get(v)
            if u != v and j is not None and after[t, j] == u:
                raise InvalidSolution(f"timestep {t + 1}: agents {i} and {j} swap between "
                                      f"{_xy(path[t, i])} and {_xy(path[t, j])} (edge "
                                      "conflict)")


def _distance_sum(free, starts, goals) -> int:
    """The sum over agents of the start-goal distance on the 4-connected free cells."""
    h, w = free.shape
    index = np.arange(h * w).reshape(h, w)
    pairs = []
    for a, b in ((free[:, :-1] & free[:, 1:], (slice(None), slice(1, None))),
                 (free[:-1, :] & free[1:, :], (slice(1, None), slice(None)))):
        first = index[: a.shape[0], : a.shape[1]][a]
        second = index[b][a]
        pairs.append((first, second))
    u = np.concatenate([p[0] for p in pairs])
    v = np.concatenate([p[1] for p in pairs])
    graph = csr_matrix((np.ones(u.size), (u, v)), shape=(h * w, h * w))
    goal_cells = goals[:, 1] * w + goals[:, 0]
    distinct, agent_row = np.unique(goal_cells, return_inverse=True)
    d = dijkstra(graph, directed=False, unweighted=True, indices=distinct)
    lengths = d[agent_row, starts[:, 1] * w + starts[:, 0]]
    if not np.isfinite(lengths).all():
        i = int(np.flatnonzero(~np.isfinite(lengths))[0])
        raise InvalidSolution(f"agent {i}: its goal {_xy(goals[i])} cannot be reached from "
                              f"its start {_xy(starts[i])}")
    return int(lengths.sum())
