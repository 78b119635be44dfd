"""The schema of a continuous-level scenario file (`layouts/thesis_*.yaml`) as frozen dataclasses.

A scenario is a rectangular floor with obstacles, where the AMR starts and, for planning tests,
where it must go. Obstacles are boxes or convex polygons: both are exact pymunk shapes and both
have a separating-axis overlap test, so the occupancy rasteriser can agree with pymunk cell for
cell (a non-convex obstacle is written as several convex ones).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from factory_sim.limits import (
    MAX_AGVS,
    MAX_DILATION_REACH_CELLS,
    MAX_DILATION_WORK,
    MAX_GRID_CELLS,
    MIN_UWB_ANCHORS,
)

from .build import bound_problem
from .layout import COORD, first_duplicate

Point = tuple[float, float]

#: where a scenario without `uwb_anchors` has them: its floor's corners, this far inside
UWB_CORNER_INSET_M = 0.2
# The smallest triangle of anchors accepted, in square metres: anchors closer to a line than this
# fix no position across it (the multilateration's normal matrix is singular).
MIN_ANCHOR_AREA_M2 = 1e-3

# Shortest side, polygon edge or polygon width accepted: anything thinner is a typo, and the
# occupancy code treats overlaps below a nanometre as touching.
MIN_SIZE_M = 1e-6


@dataclass(frozen=True)
class ObstacleConfig:
    """A static obstacle: an axis-aligned box (`min`, `max`) or a convex polygon (`points`)."""

    name: str
    kind: Literal["box", "polygon"] = "box"
    min: Point | None = field(default=None, metadata=COORD)
    max: Point | None = field(default=None, metadata=COORD)
    points: tuple[Point, ...] | None = field(default=None,
                                             metadata={**COORD, "max_len": "MAX_POLYGON_POINTS"})

    def validate(self) -> None:
        if self.kind == "box":
            if self.min is None or self.max is None:
                raise ValueError("a box needs both min and max")
            if self.points is not None:
                raise ValueError("points: only a polygon has points (a box has min and max)")
            if not all(self.max[i] - self.min[i] >= MIN_SIZE_M for i in (0, 1)):
                raise ValueError(f"min {self.min} must be below and left of max {self.max}")
        else:
            if self.min is not None or self.max is not None:
                raise ValueError("min/max: only a box has min and max (a polygon has points)")
            if self.points is None:
                raise ValueError("points: a polygon needs points")
            _check_convex(self.points)

    def vertices(self) -> tuple[Point, ...]:
        """The corners, counter-clockwise."""
        if self.kind == "box":
            (x0, y0), (x1, y1) = self.min, self.max
            return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
        pts = self.points
        return pts if _signed_area(pts) > 0 else pts[::-1]

    def contains(self, p: Point) -> bool:
        """Whether p lies inside or on the boundary of the obstacle."""
        pts = self.vertices()
        return all(_cross(a, b, p) >= 0 for a, b in zip(pts, pts[1:] + pts[:1], strict=True))


#: when a leak may start on the simulation clock
LEAK_TIME = {"min": 0.0, "max": 1e6, "unit": "s"}
#: an alarm threshold on the gas scale: clean air reads 0, so a threshold of 0 or less raises
#: the alarm before any leak
THRESHOLD = {"gt": 0.0, "max": 100.0, "unit": "",
             "why": "on the 0-100 gas scale, above clean air's 0"}


def threshold_problem(value: float) -> str | None:
    """What is wrong with an alarm threshold, or None (for thresholds given outside a file)."""
    return bound_problem(value, THRESHOLD)


def grid_problem(bounds_min: Point, bounds_max: Point, resolution_m: float,
                 robot_radius_m: float) -> str | None:
    """What makes a map's occupancy grids too big to allocate or dilate, or None.

    Checked before any grid exists: the cells are the floor's area over the resolution squared,
    and dilating by the robot's radius visits every cell once per cell of its disk.
    """
    rows, cols = (math.ceil((hi - lo) / resolution_m) for lo, hi in zip(bounds_min, bounds_max,
                                                                         strict=True))
    cells = rows * cols
    if cells > MAX_GRID_CELLS:
        return (f"the floor is {cols} x {rows} = {cells:,} cells at resolution_m "
                f"{resolution_m:g} m, more than MAX_GRID_CELLS = {MAX_GRID_CELLS:,}: "
                "choose a coarser resolution_m")
    reach = math.floor(robot_radius_m / resolution_m)
    if reach > MAX_DILATION_REACH_CELLS:
        return (f"a robot radius of {robot_radius_m:g} m is {reach} cells at resolution_m "
                f"{resolution_m:g} m, more than MAX_DILATION_REACH_CELLS = "
                f"{MAX_DILATION_REACH_CELLS}: choose a coarser resolution_m")
    disk = (2 * reach + 1) ** 2
    if cells * disk > MAX_DILATION_WORK:
        return (f"dilating {cells:,} cells by a disk of {disk:,} (a robot radius of "
                f"{robot_radius_m:g} m at resolution_m {resolution_m:g} m) is more than "
                f"MAX_DILATION_WORK = {MAX_DILATION_WORK:,} cell visits: choose a coarser "
                "resolution_m")
    return None


@dataclass(frozen=True)
class FleetConfig:
    """AGVs working the floor's guide lines (a floor layout) on the patrol's clock.

    `stop_on_alarm`: when the AMR raises the leak alarm every AGV stops where it is, the
    factory's emergency stop; off, they keep working through the search.
    """

    agvs: int = field(metadata={"min": 1, "max": MAX_AGVS, "unit": "AGVs"})
    layout: str = "factory_grid.yaml"
    robot: str = "factory_agv.yaml"
    start: str = "sw"
    dispatch: str = "nearest"
    stop_on_alarm: bool = True


@dataclass(frozen=True)
class ScenarioConfig:
    """A floor with obstacles, a start pose and an optional goal, all in metres.

    `resolution_m` is the default occupancy cell: 5 cm is about the LIDAR's ±30 mm accuracy
    (finer cells only spread its noise), under a fifth of the AMR's 0.28 m width, so dilating by
    its radius is a disk of 4-5 cells, and a 10 x 10 m floor is a modest 40,000 cells.
    `robot_radius_m` overrides the robot's own radius when given.

    For a patrol (`factory_sim.missions.patrol`): `route` is the working route's waypoints,
    `leak` where a gas leak starts at `leak_time_s` on the simulation clock, and `threshold` the
    combined filtered gas reading (0-100) at which the robot leaves its route to search; `fleet`
    the AGVs that work the same hall meanwhile. `uwb_anchors` are where the UWB anchors the AMR
    ranges to hang (at least three, on the floor, not on one line); none puts four at the
    floor's corners, 0.2 m in.
    """

    name: str
    bounds_min: Point = field(metadata=COORD)
    bounds_max: Point = field(metadata=COORD)
    start: Point = field(metadata=COORD)
    obstacles: tuple[ObstacleConfig, ...] = field(default=(),
                                                  metadata={"max_len": "MAX_OBSTACLES"})
    start_heading_deg: float = field(default=0.0,
                                     metadata={"min": -360.0, "max": 360.0, "unit": "deg"})
    goal: Point | None = field(default=None, metadata=COORD)
    resolution_m: float = field(default=0.05, metadata={"min": 0.001, "max": 10.0, "unit": "m"})
    robot_radius_m: float | None = field(default=None,
                                         metadata={"gt": 0.0, "max": 10.0, "unit": "m"})
    route: tuple[Point, ...] = field(default=(), metadata={**COORD, "max_len": "MAX_WAYPOINTS"})
    leak: Point | None = field(default=None, metadata=COORD)
    leak_time_s: float = field(default=20.0, metadata=LEAK_TIME)
    threshold: float = field(default=30.0, metadata=THRESHOLD)
    fleet: FleetConfig | None = None
    uwb_anchors: tuple[Point, ...] = field(default=(),
                                           metadata={**COORD, "max_len": "MAX_UWB_ANCHORS"})
    notes: str = ""

    def anchors(self) -> tuple[Point, ...]:
        """Where the UWB anchors are: `uwb_anchors`, or the floor's four corners inset by
        `UWB_CORNER_INSET_M` (a quarter of a side on a floor too small for that), as the thesis'
        four anchors framed its test area (§6.6)."""
        if self.uwb_anchors:
            return self.uwb_anchors
        (x0, y0), (x1, y1) = self.bounds_min, self.bounds_max
        dx = min(UWB_CORNER_INSET_M, (x1 - x0) / 4)
        dy = min(UWB_CORNER_INSET_M, (y1 - y0) / 4)
        return ((x0 + dx, y0 + dy), (x1 - dx, y0 + dy), (x1 - dx, y1 - dy), (x0 + dx, y1 - dy))

    def validate(self) -> None:
        (x0, y0), (x1, y1) = self.bounds_min, self.bounds_max
        if not (x1 - x0 >= MIN_SIZE_M and y1 - y0 >= MIN_SIZE_M):
            raise ValueError(
                f"bounds_min {self.bounds_min} must be below and left of bounds_max "
                f"{self.bounds_max}")
        if max(x1 - x0, y1 - y0) < self.resolution_m:
            raise ValueError(f"resolution_m {self.resolution_m} is larger than the floor")
        problem = grid_problem(self.bounds_min, self.bounds_max, self.resolution_m,
                               self.robot_radius_m or 0.0)
        if problem:
            raise ValueError(f"resolution_m: {problem}")
        dup = first_duplicate(ob.name for ob in self.obstacles)
        if dup is not None:
            raise ValueError(f"obstacles: duplicate name {dup!r}")
        if problem := threshold_problem(self.threshold):   # for a scenario made in code
            raise ValueError(f"threshold: {problem}")
        if self.uwb_anchors:
            _check_anchors(self.uwb_anchors, self.bounds_min, self.bounds_max)
        points = [("start", self.start), ("goal", self.goal), ("leak", self.leak)]
        points += [(f"route point {i + 1}", p) for i, p in enumerate(self.route)]
        for role, p in points:
            if p is None:
                continue
            if not (x0 < p[0] < x1 and y0 < p[1] < y1):
                raise ValueError(
                    f"{role} ({p[0]:.2f}, {p[1]:.2f}) is off the floor "
                    f"[{x0:.2f}, {x1:.2f}] x [{y0:.2f}, {y1:.2f}]")
            for ob in self.obstacles:
                if ob.contains(p):
                    raise ValueError(
                        f"{role} ({p[0]:.2f}, {p[1]:.2f}) is inside obstacle {ob.name!r}")


def _check_anchors(anchors: tuple[Point, ...], lo: Point, hi: Point) -> None:
    """Anchors that can fix a position on the floor: enough of them, on the floor (its edge
    included: anchors hang on walls), and not all on one line."""
    if len(anchors) < MIN_UWB_ANCHORS:
        raise ValueError(f"uwb_anchors: {len(anchors)} anchors are fewer than MIN_UWB_ANCHORS = "
                         f"{MIN_UWB_ANCHORS} (a position in the plane needs three ranges)")
    for i, (x, y) in enumerate(anchors):
        if not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]):
            raise ValueError(f"uwb_anchors[{i}]: ({x:.2f}, {y:.2f}) is off the floor "
                             f"[{lo[0]:.2f}, {hi[0]:.2f}] x [{lo[1]:.2f}, {hi[1]:.2f}]")
    first = anchors[0]
    far = max(anchors, key=lambda p: math.dist(p, first))
    area = max(abs(_cross(first, far, p)) / 2 for p in anchors)
    if area < MIN_ANCHOR_AREA_M2:
        raise ValueError(f"uwb_anchors: the anchors lie on one line (their largest triangle is "
                         f"{area:.2g} m^2, under {MIN_ANCHOR_AREA_M2:g} m^2), so they cannot fix "
                         "a position across it")


def _cross(a: Point, b: Point, p: Point) -> float:
    """Twice the signed area of triangle (a, b, p): positive when p is left of a -> b."""
    return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])


def _signed_area(pts: tuple[Point, ...]) -> float:
    return 0.5 * sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(pts, pts[1:] + pts[:1], strict=True))


def _check_convex(pts: tuple[Point, ...]) -> None:
    """Refuse polygons that pymunk would silently replace by their convex hull.

    Convex and simple means every corner turns the same way, by less than a half turn, and the
    turns add up to exactly one revolution (a star turns the same way but twice round).
    """
    if len(pts) < 3:
        raise ValueError(f"points: a polygon needs at least 3 points, got {len(pts)}")
    edges = [(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts, pts[1:] + pts[:1], strict=True)]
    if min(math.hypot(*e) for e in edges) < MIN_SIZE_M:
        raise ValueError("points: a polygon has a repeated point")
    turns = [math.atan2(e[0] * f[1] - e[1] * f[0], e[0] * f[0] + e[1] * f[1])
             for e, f in zip(edges, edges[1:] + edges[:1], strict=True)]
    same_way = all(t > 0 for t in turns) or all(t < 0 for t in turns)
    if not same_way or not math.isclose(abs(sum(turns)), 2 * math.pi, rel_tol=1e-6):
        raise ValueError("points: the polygon must be convex and simple, with no straight "
                         "corners (split a non-convex obstacle into convex ones)")
    area = abs(_signed_area(pts))
    longest = max(math.hypot(*e) for e in edges)
    if area / longest < MIN_SIZE_M:
        raise ValueError("points: the polygon is degenerate (too thin)")
