"""A* and weighted A* on 8-connected occupancy grids (thesis §5.2.1, and the binary-heap A* with
a proportionality constant on the heuristic that §6.3 settles on).

The search expands the open node of lowest f = g + weight·h, with a binary heap as the open list
and lazy deletion: an improved node is pushed again and its stale entries are skipped when they
surface, because a closed node is marked by its g becoming -1. Nodes are never reopened, which
keeps weighted A* within `weight` times the optimal cost for the consistent heuristics below.

Ties are broken the same way everywhere so that the plain and compiled searches agree to the
node: among equal f the cell nearer the goal by Manhattan distance (usually the deeper node)
goes first, then the smaller padded row-major cell index. An integer tie-break, rather than h
itself, lets the compiled heap pack it with the cell into one exact number. The grid is
searched as a flat array with a blocked one-cell border, so neighbours are fixed index offsets
and need no bounds checks.

Corners are never cut: a diagonal step needs both orthogonal cells beside it free. The grid is
already dilated by the robot's radius, but slipping diagonally between two blocked cells would
pass through a gap of zero width.
"""

from __future__ import annotations

import math
from functools import cache
from heapq import heappop, heappush
from itertools import pairwise

import numpy as np

from factory_sim.planning.result import Cell, PlanResult, as_grid, check_cell

SQRT2 = math.sqrt(2.0)

# h = max(dx, dy) + k * min(dx, dy) for these; "euclidean" is the straight-line distance.
# Under metric="euclidean" octile, euclidean and maxnorm are consistent (octile is exact in free
# space); under metric="maxnorm" only maxnorm is. Manhattan overestimates diagonal moves, so it
# trades the optimality guarantee for fewer expansions.
_LINEAR_HEURISTICS = {"octile": SQRT2 - 1.0, "maxnorm": 0.0, "manhattan": 1.0}
HEURISTICS = (*_LINEAR_HEURISTICS, "euclidean")
METRICS = {"euclidean": SQRT2, "maxnorm": 1.0}  # metric -> cost of a diagonal step
WASTAR_WEIGHT = 2.0


def astar(grid, start, goal, *, weight=1.0, heuristic="octile", metric="euclidean",
          nearest=False, fast=None) -> PlanResult:
    """Shortest 8-connected path from `start` to `goal` (cells, True = blocked).

    `metric="euclidean"` costs sqrt(2) per diagonal step, `"maxnorm"` costs 1 (as pyastar2d
    does); pair `"maxnorm"` with `heuristic="maxnorm"` for optimal paths, as the others
    overestimate it. `weight` > 1 scales the heuristic (weighted A*). `nearest=True` returns,
    when the goal is unreachable, the path to the reachable cell closest (Euclidean) to the
    goal, the lowest (row, col) on ties. `fast=True` uses the numba search, `False` the plain
    one, `None` numba when it is installed; both give the same path, cost and expansion count.
    Loading the compiled search takes about half a second once per process (seconds the very
    first time, while numba compiles and caches it), so one-off small queries may prefer False.
    """
    blocked = as_grid(grid)
    s = check_cell(blocked, start, "start")
    t = check_cell(blocked, goal, "goal")
    if heuristic not in HEURISTICS:
        raise ValueError(f"unknown heuristic {heuristic!r}; known: {', '.join(HEURISTICS)}")
    if metric not in METRICS:
        raise ValueError(f"unknown metric {metric!r}; known: {', '.join(METRICS)}")
    weight = float(weight)
    if not (0.0 <= weight < math.inf):
        raise ValueError(f"weight must be a finite number >= 0, got {weight}")
    search = _choose_search(fast)

    rows, cols = blocked.shape
    width = cols + 2
    free = np.zeros((rows + 2, width), dtype=np.uint8)
    free[1:-1, 1:-1] = ~blocked
    free = free.ravel()
    start_i = (s[0] + 1) * width + s[1] + 1
    goal_i = (t[0] + 1) * width + t[1] + 1
    linear = heuristic in _LINEAR_HEURISTICS
    hk = _LINEAR_HEURISTICS.get(heuristic, 0.0)
    diag = METRICS[metric]
    cells = free.tobytes() if search is search_plain else free
    found, end, expanded, parent = search(cells, width, start_i, goal_i, weight, linear, hk, diag,
                                          nearest)
    if not (found or nearest):
        return PlanResult(False, (), math.inf, int(expanded))
    path = _trace(parent, start_i, int(end), width)
    return PlanResult(bool(found), path, path_cost(path, diag), int(expanded),
                      None if found else path[-1])


def wastar(grid, start, goal, *, weight=WASTAR_WEIGHT, heuristic="octile", nearest=False,
           fast=None) -> PlanResult:
    """Weighted A*: the thesis' binary-heap A* with a proportionality constant on the heuristic.

    The thesis takes the constant from its simulator's A* without stating its value; 2.0 is the
    classic choice: the cost is at most twice the optimum, and on 20 %-blocked random grids it
    came out about 4 % above it with 15 to 60 times fewer expansions (benchmarks/bench_astar.py).
    In mazes, where the heuristic cannot help, it expands as much as A*. Diagonals cost sqrt(2).
    """
    return astar(grid, start, goal, weight=weight, heuristic=heuristic, metric="euclidean",
                 nearest=nearest, fast=fast)


def path_cost(path, diag: float = SQRT2) -> float:
    """Length of an 8-connected cell path: 1 per straight step, `diag` per diagonal step.

    Summed from the start, in the order the search accumulates g, so it equals g exactly."""
    cost = 0.0
    for (r0, c0), (r1, c1) in pairwise(path):
        cost += diag if r0 != r1 and c0 != c1 else 1.0
    return cost


def search_plain(free, width, start, goal, weight, linear, hk, diag, track):
    """The A* loop in plain Python over a padded flat grid (`free[i]` truthy = free).

    Returns (found, end, expanded, parent): `end` is the goal when found, else (with `track`)
    the expanded cell nearest the goal. Written for CPython speed: lists, local names, heapq.
    """
    g = [math.inf] * len(free)
    parent = [-1] * len(free)
    goal_r, goal_c = divmod(goal, width)
    r, c = divmod(start, width)
    dx, dy = abs(c - goal_c), abs(r - goal_r)
    g[start] = 0.0
    heap = [(weight * _h(dx, dy, linear, hk), dx + dy, start)]
    straight = ((1, 0, 1), (-1, 0, -1), (width, 1, 0), (-width, -1, 0))
    diagonal = ((width + 1, 1, 1, 1, width), (width - 1, 1, -1, -1, width),
                (1 - width, -1, 1, 1, -width), (-1 - width, -1, -1, -1, -width))
    expanded = 0
    best, best_d2 = start, math.inf
    while heap:
        n = heappop(heap)[2]
        gn = g[n]
        if gn < 0.0:
            continue
        g[n] = -1.0
        expanded += 1
        if n == goal:
            return True, n, expanded, parent
        r, c = divmod(n, width)
        dr0 = r - goal_r
        dc0 = c - goal_c
        if track:
            d2 = dr0 * dr0 + dc0 * dc0
            if d2 < best_d2 or (d2 == best_d2 and n < best):
                best, best_d2 = n, d2
        # straight and diagonal moves relax in two loops, the heuristic written out in each:
        # side checks on every move or a call per neighbour would add to the time per
        # expansion, which has a target (benchmarks/bench_astar.py)
        for off, dr, dc in straight:
            m = n + off
            if free[m]:
                ng = gn + 1.0
                if ng < g[m]:
                    g[m] = ng
                    parent[m] = n
                    dx = abs(dc0 + dc)
                    dy = abs(dr0 + dr)
                    if linear:
                        h = dx + hk * dy if dx >= dy else dy + hk * dx
                    else:
                        h = math.sqrt(dx * dx + dy * dy)
                    heappush(heap, (ng + weight * h, dx + dy, m))
        for off, dr, dc, side_c, side_r in diagonal:
            m = n + off
            if free[m] and free[n + side_c] and free[n + side_r]:
                ng = gn + diag
                if ng < g[m]:
                    g[m] = ng
                    parent[m] = n
                    dx = abs(dc0 + dc)
                    dy = abs(dr0 + dr)
                    if linear:
                        h = dx + hk * dy if dx >= dy else dy + hk * dx
                    else:
                        h = math.sqrt(dx * dx + dy * dy)
                    heappush(heap, (ng + weight * h, dx + dy, m))
    return False, best, expanded, parent


def _h(dx, dy, linear, hk) -> float:
    if linear:
        return dx + hk * dy if dx >= dy else dy + hk * dx
    return math.sqrt(dx * dx + dy * dy)


def _trace(parent, start: int, end: int, width: int) -> tuple[Cell, ...]:
    """Cells from start to end along the parent links, in unpadded (row, col)."""
    chain = [end]
    while chain[-1] != start:
        chain.append(int(parent[chain[-1]]))
    return tuple((i // width - 1, i % width - 1) for i in reversed(chain))


@cache
def _load_fast():
    """The compiled search, or None when numba is not installed (looked up once)."""
    try:
        from factory_sim.planning._astar_numba import search
    except ImportError:
        return None
    return search


def _choose_search(fast):
    """The search `fast` asks for: True compiled (or ImportError), False plain, None either."""
    if fast is False:
        return search_plain
    compiled = _load_fast()
    if compiled is None and fast:
        raise ImportError("fast=True needs numba: install factory-sim with the 'fast' extra")
    return compiled or search_plain
