"""LIDAR ray casting against a scenario's obstacles: pymunk (the reference) and a fast kernel.

The fast kernel casts every ray against every edge at once. Edges are *directed*: each runs
counter-clockwise round its obstacle, so the obstacle lies on its left and its outer side on the
right. Rays start in free space (a sensor inside an obstacle has collided, and pymunk would then
report 0 m for every ray), so the first surface a ray meets is always an edge it approaches
from outside: edges with the origin on their inner side are dropped before any ray is tested.
A ray that hits nothing within `max_range_m` has range `inf`, not `max_range_m`, so a wall
exactly at the limit and empty space stay distinguishable; callers that want a "no return"
value pick their own.

`cast(..., fast=None)` runs the loop compiled with numba when numba is installed, and otherwise
the numpy kernel; both do the same floating-point operations in the same order, so they agree to
the last bit, and they agree with pymunk to rounding except for rays that graze a corner.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from functools import cache

import numpy as np
import pymunk

from factory_sim.config.scenario import ObstacleConfig, ScenarioConfig

from .space import scenario_obstacles


def segments_of(scenario: ScenarioConfig) -> np.ndarray:
    """The directed edges (x0, y0, x1, y1) of every shape `scenario_space` builds, as (M, 4).

    These are the scenario's obstacles and the walls that fence its floor, so casting against
    them sees what a pymunk query of that space sees from any point of free space.
    """
    return obstacle_segments(scenario_obstacles(scenario))


def obstacle_segments(obstacles: Iterable[ObstacleConfig]) -> np.ndarray:
    """The directed edges (x0, y0, x1, y1) of the obstacles' outlines, as (M, 4)."""
    edges = []
    for ob in obstacles:
        pts = ob.vertices()
        edges += [(*a, *b) for a, b in zip(pts, pts[1:] + pts[:1], strict=True)]
    return np.array(edges, dtype=float).reshape(-1, 4)


def cast_pymunk(space: pymunk.Space, origin_xy, angles_rad, max_range_m: float) -> np.ndarray:
    """Ranges along world-frame `angles_rad` from `origin_xy`: one pymunk segment query per ray.

    The reference the fast kernel is tested against; `inf` where nothing is hit in range.
    """
    ox, oy = (float(v) for v in origin_xy)
    ux, uy = _directions(angles_rad)
    everything = pymunk.ShapeFilter()
    ranges = np.full(ux.shape, np.inf)
    for i, (dx, dy) in enumerate(zip(ux.tolist(), uy.tolist(), strict=True)):
        end = (ox + max_range_m * dx, oy + max_range_m * dy)
        info = space.segment_query_first((ox, oy), end, 0.0, everything)
        if info is not None:
            ranges[i] = info.alpha * max_range_m
    return ranges


def cast(segments: np.ndarray, origin_xy, angles_rad, max_range_m: float,
         fast: bool | None = None) -> np.ndarray:
    """Ranges along world-frame `angles_rad` from `origin_xy`, a point in free space, to the
    nearest directed segment facing it.

    `inf` where nothing is hit within `max_range_m`. `fast=True` uses numba (ImportError without
    it), `False` numpy, `None` numba when installed. The first numba call compiles the loop (or
    loads it from numba's cache), so a single cast in a fresh process may prefer False.
    """
    ox, oy = (float(v) for v in origin_xy)
    ux, uy = _directions(angles_rad)
    front = _front_faces(np.asarray(segments, dtype=float).reshape(-1, 4), ox, oy)
    kernel = _choose_kernel(fast)
    if kernel is None:
        return _cast_numpy(ux, uy, *front, float(max_range_m))
    ranges = np.empty(ux.shape)
    kernel(ux, uy, *front, float(max_range_m), ranges)
    return ranges


def _directions(angles_rad) -> tuple[np.ndarray, np.ndarray]:
    angles = np.asarray(angles_rad, dtype=float).ravel()
    return np.cos(angles), np.sin(angles)


def _front_faces(seg: np.ndarray, ox: float, oy: float) -> tuple[np.ndarray, ...]:
    """Per segment facing the origin: its outward normal n, direction e, the origin's outward
    distance d = (o - a) . n (scaled by |e|), c = (o - a) . e and |e|^2.

    Segments with the origin on their inner side (d < 0) can never be hit, so they are dropped
    here once rather than tested against every ray.
    """
    ex, ey = seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]
    nx, ny = ey, -ex
    rx, ry = ox - seg[:, 0], oy - seg[:, 1]
    d = rx * nx + ry * ny
    keep = d >= 0
    c = rx * ex + ry * ey
    ee = ex * ex + ey * ey
    return tuple(np.ascontiguousarray(v[keep]) for v in (nx, ny, ex, ey, d, c, ee))


def _cast_numpy(ux, uy, nx, ny, ex, ey, d, c, ee, max_range_m) -> np.ndarray:
    """All rays x front faces at once: t = d / -(u . n) where the ray approaches the face, then
    the hit is on the edge when c + t (u . e), the projection of the hit along e, is in [0, |e|^2].
    """
    den = -(ux[:, None] * nx[None, :] + uy[:, None] * ny[None, :])
    approaching = den > 0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):   # faces not approached
        t = d[None, :] / den
        along = c[None, :] + t * (ux[:, None] * ex[None, :] + uy[:, None] * ey[None, :])
    hit = approaching & (t <= max_range_m) & (along >= 0) & (along <= ee[None, :])
    t = np.where(hit, t, np.inf)
    return t.min(axis=1, initial=np.inf)


def _cast_loop(ux, uy, nx, ny, ex, ey, d, c, ee, max_range_m, out):
    """The numpy kernel's arithmetic, one ray and one face at a time (compiled by numba)."""
    for i in range(ux.shape[0]):
        best = math.inf
        for j in range(nx.shape[0]):
            den = -(ux[i] * nx[j] + uy[i] * ny[j])
            if not den > 0:
                continue
            t = d[j] / den
            if t > max_range_m or t >= best:
                continue
            along = c[j] + t * (ux[i] * ex[j] + uy[i] * ey[j])
            if along >= 0 and along <= ee[j]:
                best = t
        out[i] = best


@cache
def _compiled():
    """The numba-compiled loop, or None when numba is not installed (looked up once)."""
    try:
        import numba
    except ImportError:
        return None
    return numba.njit(cache=True, nogil=True)(_cast_loop)


def _choose_kernel(fast: bool | None):
    """The compiled loop for True (or ImportError) and None-with-numba; None means numpy."""
    if fast is False:
        return None
    compiled = _compiled()
    if compiled is None and fast:
        raise ImportError("fast=True needs numba: install factory-sim with the 'fast' extra")
    return compiled
