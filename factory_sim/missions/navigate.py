"""One planned trip on a scenario map: occupancy grid, planner, and the AMR driving the path.

The planner works on the grid dilated by the robot's radius (Eq. 4.13); its path, in cells, is
turned into points every 0.20 m (the working route's spacing, §5.1) that the point follower
drives in the 40 ms loop, so the executing time and the encoder distance are measured the way
the thesis measured them in SimTwo (§6.3).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from factory_sim.config.amr import AmrConfig
from factory_sim.config.scenario import ScenarioConfig
from factory_sim.config.uwb import UwbConfig
from factory_sim.errors import FactorySimError
from factory_sim.planning import PlanResult, plan, sample_path, smooth_path
from factory_sim.robot import DriveResult, drive_points
from factory_sim.world import GridFrame, scenario_grid
from factory_sim.world.raycast import segments_of

ROUTE_SPACING_M = 0.20
GOAL_REACHED_M = 0.10   # the goal criterion of §6.3


class NavigationError(FactorySimError, ValueError):
    """A trip that cannot be planned as asked (a start or goal off the floor or in an obstacle)."""


@dataclass(frozen=True)
class NavigationResult:
    """A planned path and, when it was driven, how the robot did."""

    scenario: str
    planner: str
    seed: int
    start: tuple[float, float]
    goal: tuple[float, float]
    found: bool
    length_m: float
    planning_time_s: float
    nodes_expanded: int
    path: tuple[tuple[float, float], ...]
    nearest: tuple[float, float] | None
    drive: DriveResult | None = field(repr=False)
    frame: GridFrame = field(repr=False)
    grid: np.ndarray = field(repr=False)

    def to_dict(self) -> dict:
        d = {"scenario": self.scenario, "planner": self.planner, "seed": self.seed,
             "start": list(self.start), "goal": list(self.goal), "found": self.found,
             "length_m": round(self.length_m, 4),
             "planning_time_s": round(self.planning_time_s, 6),
             "nodes_expanded": self.nodes_expanded,
             "path": [[round(x, 3), round(y, 3)] for x, y in self.path],
             "nearest": list(self.nearest) if self.nearest else None}
        if self.drive is not None:
            d |= {"executing_time_s": round(self.drive.time_s, 3),
                  "distance_m": round(self.drive.distance_odometry_m, 4),
                  "reached": self.drive.reached, "cross_track_m": self.drive.to_dict()[
                      "cross_track"], "localization": self.drive.localization,
                  "localization_rmse": self.drive.localization_rmse}
        return d


def robot_radius_m(amr: AmrConfig) -> float:
    """The radius that obstacles grow by: half the robot's diagonal, so any heading fits."""
    return math.hypot(amr.width_m, amr.length_m) / 2


def planner_options(name: str, frame: GridFrame, seed: int, weight: float | None = None,
                    step_m: float = 1.0, max_nodes: int = 2000) -> dict:
    """Planner options in cells, from the metres users think in."""
    if name == "rrtstar":
        step = step_m / frame.resolution_m
        return {"seed": seed, "step": step, "radius": 2.0 * step, "max_nodes": max_nodes,
                "goal_tolerance": GOAL_REACHED_M / frame.resolution_m}
    return {} if weight is None else {"weight": weight}


def navigate(scenario: ScenarioConfig, amr: AmrConfig, *, start=None, goal=None,
             planner: str = "astar", seed: int = 0, options: dict | None = None,
             smooth: bool = False, drive: bool = True, nearest: bool = True,
             odometry_feedback: bool = False, localization: str | None = None,
             uwb: UwbConfig | None = None, source: str = "<scenario>") -> NavigationResult:
    """Plan from `start` to `goal` (the scenario's own by default) and drive the path.

    The controller steers from the true pose, as in the thesis' SimTwo runs where the simulator
    reports it, or with `odometry_feedback` from the encoders alone (odometry drift then shows
    as the robot leaving the path), or from the estimator `localization` names (its UWB
    anchors the scenario's, its ranging `uwb`, the shipped Pozyx by default). Distance travelled is
    always the encoders' (§6.3).
    """
    frame, _raw, grid = scenario_grid(scenario, robot_radius_m(amr))
    start, goal = trip_ends(scenario, frame, grid, start, goal, source)
    cells = {name: frame.to_cell(*xy) for name, xy in (("start", start), ("goal", goal))}
    opts = planner_options(planner, frame, seed) | (options or {})
    t0 = time.perf_counter()
    result: PlanResult = plan(planner, grid, cells["start"], cells["goal"], nearest=nearest,
                              **opts)
    planning_time = time.perf_counter() - t0
    path_cells = smooth_path(grid, result.path) if smooth and result.path else result.path
    points = [frame.to_world(*c) for c in path_cells]
    if points:   # the cells' centres stand for the exact start and goal
        points[0] = start
        if result.found:
            points[-1] = goal
    driven = None
    if drive and len(points) > 1:
        route = sample_path(np.array(points), ROUTE_SPACING_M)
        heading = math.radians(scenario.start_heading_deg)
        driven = drive_points(amr, (start[0], start[1], heading), route[1:],
                              rng=np.random.default_rng(seed), use_odometry=odometry_feedback,
                              localization=localization, anchors=scenario.anchors(),
                              segments=segments_of(scenario), uwb=uwb)
    length = float(np.sum(np.hypot(*np.diff(np.array(points), axis=0).T))) if points else 0.0
    near = frame.to_world(*result.nearest) if result.nearest is not None else None
    return NavigationResult(
        scenario=scenario.name, planner=planner, seed=seed, start=start, goal=goal,
        found=result.found, length_m=length, planning_time_s=planning_time,
        nodes_expanded=result.expanded, path=tuple(points), nearest=near, drive=driven,
        frame=frame, grid=grid)


def trip_ends(scenario: ScenarioConfig, frame: GridFrame, grid: np.ndarray, start, goal,
              source: str):
    """The trip's start and goal (the scenario's own by default), both on the floor and free
    on `grid`, the fully known dilated map; NavigationError names the one that is not."""
    start = tuple(float(v) for v in (scenario.start if start is None else start))
    goal = scenario.goal if goal is None else goal
    if goal is None:
        raise NavigationError(f"{source}: goal: the scenario has none; give one as X,Y")
    goal = tuple(float(v) for v in goal)
    for name, xy in (("start", start), ("goal", goal)):
        _check_free(frame, grid, xy, name, source)
    return start, goal


def _check_free(frame: GridFrame, grid: np.ndarray, xy, name: str, source: str) -> None:
    cell = frame.to_cell(*xy)
    where = f"{name} ({xy[0]:.2f}, {xy[1]:.2f})"
    if not frame.contains(cell):
        raise NavigationError(f"{source}: {name}: {where} is off the floor")
    if grid[cell]:
        raise NavigationError(f"{source}: {name}: {where} is inside an obstacle or too close "
                              "to one for the robot")
