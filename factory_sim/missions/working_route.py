"""The AMR's working route (thesis §5.1, §6.2): user waypoints -> an interpolating spline from
the robot's position -> points every 0.20 m -> the point follower drives them.

The result says how closely the driven path kept to the route (the cross-track error behind the
thesis' Fig. 6.2) and whether the route, as drawn, keeps clear of the map's obstacles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from factory_sim.config.amr import AmrConfig
from factory_sim.config.scenario import ScenarioConfig
from factory_sim.config.uwb import UwbConfig
from factory_sim.missions.navigate import NavigationError, robot_radius_m
from factory_sim.robot import DriveResult, drive_points, spline_route
from factory_sim.world import GridFrame, scenario_grid
from factory_sim.world.raycast import segments_of

#: a loop like the user's route of Fig. 6.2, on the default open floor
DEFAULT_WAYPOINTS = ((4.0, 1.0), (5.0, 2.5), (4.0, 4.0), (2.0, 4.0), (1.0, 2.5), (1.2, 1.2))
SPACING_M = 0.20


@dataclass(frozen=True)
class RouteResult:
    """A working route and the drive along it."""

    scenario: str
    waypoints: tuple[tuple[float, float], ...]
    route: np.ndarray = field(repr=False)
    route_length_m: float
    clear: bool
    drive: DriveResult = field(repr=False)
    frame: GridFrame = field(repr=False)
    grid: np.ndarray = field(repr=False)

    def to_dict(self) -> dict:
        return {"scenario": self.scenario, "waypoints": [list(p) for p in self.waypoints],
                "samples": len(self.route), "route_length_m": round(self.route_length_m, 4),
                "clear": self.clear, **self.drive.to_dict()}


def drive_route(scenario: ScenarioConfig, amr: AmrConfig, waypoints=DEFAULT_WAYPOINTS, *,
                start=None, seed: int = 0, method: str = "catmull_rom",
                odometry_feedback: bool = False, localization: str | None = None,
                uwb: UwbConfig | None = None, source: str = "<scenario>") -> RouteResult:
    """Build the spline from the start through `waypoints` and drive it, steering by
    `localization` (an estimator's name; by default the truth, or with `odometry_feedback` the
    odometry), its UWB anchors the scenario's and its ranging `uwb` (the shipped Pozyx)."""
    frame, _raw, grid = scenario_grid(scenario, robot_radius_m(amr))
    start = tuple(scenario.start if start is None else start)
    for name, xy in [("start", start)] + [(f"waypoint {i + 1}", p)
                                          for i, p in enumerate(waypoints)]:
        cell = frame.to_cell(*xy)
        if not frame.contains(cell) or any(ob.contains(xy) for ob in scenario.obstacles):
            raise NavigationError(f"{source}: {name} ({xy[0]:.2f}, {xy[1]:.2f}) is off the "
                                  "floor or inside an obstacle")
    route = spline_route(start, waypoints, SPACING_M, method=method)
    if len(route) < 2:
        raise NavigationError(f"{source}: the route has no length: give a waypoint away from "
                              "the start")
    rows, cols = frame.cells(route)
    inside = (rows >= 0) & (rows < frame.shape[0]) & (cols >= 0) & (cols < frame.shape[1])
    clear = bool(inside.all() and not grid[rows[inside], cols[inside]].any())
    heading = math.radians(scenario.start_heading_deg)
    drive = drive_points(amr, (start[0], start[1], heading), route[1:],
                         rng=np.random.default_rng(seed), use_odometry=odometry_feedback,
                         localization=localization, anchors=scenario.anchors(),
                         segments=segments_of(scenario), uwb=uwb)
    length = float(np.sum(np.hypot(*np.diff(route, axis=0).T)))
    return RouteResult(scenario.name, tuple(tuple(p) for p in waypoints), route, length, clear,
                       drive, frame, grid)
