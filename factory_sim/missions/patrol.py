"""A patrol with gas detection and source search (thesis §4.3, §6.4.1-6.4.2).

The AMR drives its working route (the spline of `working_route`, points every 0.20 m) in the
40 ms loop, round and round, while its gas array samples the plume at the robot's true position
every step; the plume is zero before the leak starts. When the combined filtered reading reaches
the threshold the robot leaves the route and searches: the strategy gives targets, and the robot
drives to each with the LIDAR mapping, planning and replanning of `explore.MapNavigator`, going
to the nearest reachable point when a target lies in or behind an obstacle, as in §6.4.2. On
arrival the strategy gets the reading there. Once it declares the source the robot drives to its
estimate. LIDAR mapping runs throughout, so the map built on the route serves the search.
Collisions are pymunk contacts of the real footprint with the real obstacles.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from factory_sim.config.amr import AmrConfig
from factory_sim.config.build import load_config
from factory_sim.config.gas import GasArrayConfig, PlumeConfig
from factory_sim.config.lidar import LidarConfig
from factory_sim.config.scenario import ScenarioConfig, threshold_problem
from factory_sim.config.shipped import shipped_path
from factory_sim.robot import PointFollower, spline_route
from factory_sim.robot.body import AmrBody
from factory_sim.search import STRATEGIES, make_strategy
from factory_sim.search.harness import is_success
from factory_sim.world.plume import Leak, make_plume

from .explore import MapNavigator
from .fleet_clock import FleetOutcome, SharedFleet
from .navigate import NavigationError
from .search_phase import Seeker
from .working_route import SPACING_M

#: the states of the trace: on the route, driving to a search target, to the estimate, stopped
STATES = ("route", "search", "approach", "done")
#: targets are kept this far inside the floor's edge
EDGE_MARGIN_M = 0.3
#: clearance kept beyond the robot's radius on the map: the LIDAR's ±3 cm and a 5 cm cell
CLEARANCE_M = 0.06
#: how long the robot stands at each search target before the strategy gets its reading
SETTLE_S = 1.0


@dataclass(frozen=True)
class PatrolResult:
    """One patrol: when the leak was noticed, how the search went, and the whole time series.

    `trace` has one row per 40 ms step plus the start: t, x, y, theta, the raw and the filtered
    reading of each sensor, and the state index into `STATES`. `wall_time_s` is the one field
    that varies between identical runs.
    """

    scenario: str
    strategy: str
    leak_xy: tuple[float, float]
    leak_time_s: float
    threshold: float
    detected: bool
    detection_time_s: float | None
    detection_xy: tuple[float, float] | None
    found: bool
    found_time_s: float | None
    source_estimate: tuple[float, float] | None
    final_distance_to_source_m: float
    min_distance_to_source_m: float
    path_length_m: float
    search_path_length_m: float
    collisions: int
    replans: int
    sim_time_s: float
    wall_time_s: float
    sensor_names: tuple[str, ...]
    trace: np.ndarray = field(repr=False)
    route: np.ndarray = field(repr=False)
    targets: tuple[tuple[float, float], ...] = field(repr=False)
    leak: Leak = field(repr=False)
    map_grid: np.ndarray = field(repr=False)
    map_frame: object = field(repr=False)
    fleet: FleetOutcome | None = field(default=None, repr=False)

    @property
    def source_error_m(self) -> float | None:
        if self.source_estimate is None:
            return None
        return math.dist(self.source_estimate, self.leak_xy)

    @property
    def success(self) -> bool:
        """The verdict of the studies and the search benchmark: the robot came within 0.5 m of
        the source and declared it within 1.0 m of the truth."""
        return is_success(self.found, self.source_error_m, self.min_distance_to_source_m)

    def to_dict(self) -> dict:
        """The scalar outcome, JSON-ready."""
        def r(v, n=3):
            return None if v is None else round(v, n)

        def pt(p):
            return None if p is None else [round(p[0], 4), round(p[1], 4)]
        return {"scenario": self.scenario, "search": self.strategy, "leak": pt(self.leak_xy),
                "leak_time_s": self.leak_time_s, "threshold": self.threshold,
                "detected": self.detected, "detection_time_s": r(self.detection_time_s),
                "detection_xy": pt(self.detection_xy), "found": self.found,
                "success": self.success,
                "found_time_s": r(self.found_time_s),
                "source_estimate": pt(self.source_estimate),
                "source_error_m": r(self.source_error_m, 4),
                "final_distance_to_source_m": r(self.final_distance_to_source_m, 4),
                "min_distance_to_source_m": r(self.min_distance_to_source_m, 4),
                "path_length_m": r(self.path_length_m, 4),
                "search_path_length_m": r(self.search_path_length_m, 4),
                "targets": len(self.targets), "collisions": self.collisions,
                "replans": self.replans, "sim_time_s": r(self.sim_time_s),
                "wall_time_s": r(self.wall_time_s, 3),
                "speed_over_real_time": r(self.sim_time_s / max(self.wall_time_s, 1e-9), 1),
                "fleet": None if self.fleet is None else self.fleet.to_dict()}

    def trace_csv(self) -> str:
        """The time series as CSV text."""
        head = ["t_s", "x_m", "y_m", "theta_rad"]
        head += [f"raw_{n}" for n in self.sensor_names]
        head += [f"filtered_{n}" for n in self.sensor_names]
        lines = [",".join([*head, "state"])]
        for row in self.trace:
            values = [f"{row[0]:.2f}", *(f"{v:.4f}" for v in row[1:-1])]
            lines.append(",".join([*values, STATES[int(row[-1])]]))
        return "\n".join(lines) + "\n"


def load_gas_array(path=None) -> GasArrayConfig:
    return load_config(GasArrayConfig, path or shipped_path("robots", "gas_sensors.yaml"))


def load_lidar(path=None) -> LidarConfig:
    return load_config(LidarConfig, path or shipped_path("robots", "hokuyo_urg04lx.yaml"))


def check_leak(scenario: ScenarioConfig, leak, source: str = "<scenario>") -> tuple[float, float]:
    """The leak as a point on the floor and outside every obstacle, or a NavigationError."""
    if leak is None:
        raise NavigationError(f"{source}: the scenario has no leak: give one (--leak X,Y)")
    (x0, y0), (x1, y1) = scenario.bounds_min, scenario.bounds_max
    x, y = float(leak[0]), float(leak[1])
    if not (x0 < x < x1 and y0 < y < y1):
        raise NavigationError(f"{source}: leak ({x:.2f}, {y:.2f}) is off the floor "
                              f"[{x0:.2f}, {x1:.2f}] x [{y0:.2f}, {y1:.2f}]")
    for ob in scenario.obstacles:
        if ob.contains((x, y)):
            raise NavigationError(f"{source}: leak ({x:.2f}, {y:.2f}) is inside obstacle "
                                  f"{ob.name!r}")
    return x, y


def run_patrol(scenario: ScenarioConfig, amr: AmrConfig, *, leak=None,
               leak_time_s: float | None = None, threshold: float | None = None,
               planner: str = "wastar", search: str = "thesis", seed: int = 0,
               max_time_s: float = 600.0, settle_s: float = SETTLE_S,
               plume: PlumeConfig | None = None,
               gas: GasArrayConfig | None = None, lidar: LidarConfig | None = None,
               stop_agvs: bool | None = None,
               source: str = "<scenario>") -> PatrolResult | list[PatrolResult]:
    """Patrol `scenario`'s route until a leak is found or `max_time_s` passes.

    `leak`, `leak_time_s` and `threshold` default to the scenario's. At each search target the
    robot stands `settle_s` and the strategy gets the reading corrected for the sensors' lag
    (`search_phase.settled_reading`); 0 hands it the filtered reading on arrival.
    `search="all"` runs every registered strategy on the same scenario and seed and returns
    their results in a list.
    A scenario with a `fleet` runs its AGVs on the same clock; `stop_agvs` (default: the
    scenario's `stop_on_alarm`) stops them where they are when the alarm is raised.
    """
    if search == "all":
        return [run_patrol(scenario, amr, leak=leak, leak_time_s=leak_time_s,
                           threshold=threshold, planner=planner, search=name, seed=seed,
                           max_time_s=max_time_s, settle_s=settle_s, plume=plume, gas=gas,
                           lidar=lidar, stop_agvs=stop_agvs,
                           source=source) for name in sorted(STRATEGIES)]
    wall_start = time.perf_counter()
    leak_xy = check_leak(scenario, scenario.leak if leak is None else leak, source)
    leak_time = scenario.leak_time_s if leak_time_s is None else float(leak_time_s)
    threshold = scenario.threshold if threshold is None else float(threshold)
    if problem := threshold_problem(threshold):
        raise NavigationError(f"threshold: {problem}")
    if not scenario.route:
        raise NavigationError(f"{source}: the scenario has no route (the working route's "
                              "waypoints)")
    the_leak = Leak(leak_xy, leak_time, make_plume(plume or PlumeConfig()))
    gas_array_cfg = gas or load_gas_array()
    rng = np.random.default_rng(seed)
    encoder_rng, lidar_rng, gas_rng, strategy_rng = rng.spawn(4)
    fleet = (None if scenario.fleet is None
             else SharedFleet(scenario.fleet, seed, source, stop_on_alarm=stop_agvs))
    strategy = make_strategy(search, strategy_rng)

    start = (float(scenario.start[0]), float(scenario.start[1]))
    pose = (*start, math.radians(scenario.start_heading_deg))
    # The patrol is a loop: from the start through the waypoints and back to the start.
    route = spline_route(start, [*scenario.route, start], SPACING_M)
    route_targets = [tuple(p) for p in route[1:]]
    dt = amr.controller.period_s
    follower = PointFollower(amr)
    body = AmrBody(scenario, amr, pose, encoder_rng, gas_array_cfg, gas_rng, the_leak)
    nav = MapNavigator(scenario, amr, lidar or load_lidar(), pose, lidar_rng, planner=planner,
                       margin_m=CLEARANCE_M)
    sensors = body.sensors
    lo = np.array(scenario.bounds_min) + EDGE_MARGIN_M
    hi = np.array(scenario.bounds_max) - EDGE_MARGIN_M

    n_sensors = len(sensors.names)
    rows = [[0.0, *pose, *([0.0] * (2 * n_sensors)), 0]]
    seeker = Seeker(strategy, nav, sensors, lo, hi, settle_s, dt)
    state = "route"
    detection_time = detection_xy = None
    search_length = 0.0
    reading = 0.0

    max_steps = math.floor(max_time_s / dt + 1e-9)
    steps = 0
    while steps < max_steps and state != "done":
        now = steps * dt
        if state == "route":
            cmd = follower.command(pose, route_targets)
            if cmd.done:          # round again
                follower.reset()
                cmd = follower.command(pose, route_targets)
        else:
            cmd = seeker.command(pose, now, rows, reading)
            state = seeker.phase
            if state == "done":
                break
        before = pose
        body.advance(*((0.0, 0.0) if cmd is None else (cmd.v_left_mps, cmd.v_right_mps)),
                     now + dt)
        pose, raw, filtered = body.pose, body.raw, body.filtered
        steps += 1
        nav.observe(before, pose, now, dt)
        if state != "route":
            search_length += math.dist(before[:2], pose[:2])
        reading = sensors.combined(filtered)
        rows.append([now + dt, *pose, *raw, *filtered, STATES.index(state)])
        if state == "route" and reading >= threshold:
            detection_time, detection_xy = now + dt, (float(pose[0]), float(pose[1]))
            if fleet is not None:   # stopped AGVs are obstacles of the search from now on
                stopped = fleet.alarm(detection_time)
                if stopped:
                    body.add_obstacles(stopped)
                    nav.add_obstacles(stopped)
            seeker.begin(pose, reading, now + dt)
            state = seeker.phase

    if state == "done" and rows[-1][-1] != STATES.index("done"):
        rows[-1][-1] = STATES.index("done")
    trace = np.array(rows, dtype=float)
    xy = trace[:, 1:3]
    dist = np.hypot(*(xy - np.array(leak_xy)).T)
    found = seeker.found
    return PatrolResult(
        scenario=scenario.name, strategy=_name_of(search), leak_xy=leak_xy,
        leak_time_s=leak_time,
        threshold=threshold, detected=detection_time is not None,
        detection_time_s=detection_time, detection_xy=detection_xy, found=found,
        found_time_s=seeker.found_time_s if found else None,
        source_estimate=tuple(strategy.estimate) if found else None,
        final_distance_to_source_m=float(dist[-1]), min_distance_to_source_m=float(dist.min()),
        path_length_m=float(np.hypot(*np.diff(xy, axis=0).T).sum()),
        search_path_length_m=search_length, collisions=body.collisions,
        replans=nav.replans, sim_time_s=steps * dt,
        wall_time_s=time.perf_counter() - wall_start, sensor_names=sensors.names, trace=trace,
        route=route, targets=tuple(seeker.targets), leak=the_leak, map_grid=nav.grid,
        map_frame=nav.frame, fleet=None if fleet is None else fleet.outcome(steps * dt))


def _name_of(search) -> str:
    """A strategy's name in results: the registered name given, or its factory's own name."""
    return search if isinstance(search, str) else getattr(search, "__name__", type(search).__name__)
