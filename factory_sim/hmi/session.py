"""The patrol's AMR as a session an operator steers live, stepped 40 ms at a time.

It composes the blocks `run_patrol` is built of, seeded the same way: the point follower on a
working route the operator clicks (a spline from where the robot stands, sampled every 0.20 m,
closed back to that point when it loops), the encoders and the kinematics, the footprint
checker, the LIDAR mapping of `MapNavigator`, the gas array, and the search (`Seeker`). A leak
starts when the operator says; crossing the threshold on the route starts the search. In
teleoperation the operator's twist drives the wheels instead, and a step that would push the
body into an obstacle is not taken (the operator sees the stop), while sensing and mapping go on.

Laying the route is the one operator action whose work grows with what is asked (up to
`limits.MAX_ROUTE_WAYPOINTS` waypoints and `limits.MAX_ROUTE_SPAN_M` of spline), so a caller
serving several operators may lay it elsewhere: with `defer_routes` set, an edit only numbers
a new route version; `route_request` snapshots what to lay, `lay_route` lays it touching
nothing the steps use, and `install_route` puts it in place unless a newer edit came since.
"""

from __future__ import annotations

import math
from collections import deque
from typing import NamedTuple

import numpy as np

from factory_sim.config.amr import AmrConfig
from factory_sim.config.gas import GasArrayConfig, PlumeConfig
from factory_sim.config.lidar import LidarConfig
from factory_sim.config.scenario import ScenarioConfig
from factory_sim.limits import MAX_ROUTE_SPAN_M, MAX_ROUTE_WAYPOINTS
from factory_sim.missions.explore import MapNavigator
from factory_sim.missions.navigate import NavigationError
from factory_sim.missions.patrol import (
    CLEARANCE_M,
    EDGE_MARGIN_M,
    SETTLE_S,
    check_leak,
    load_gas_array,
    load_lidar,
)
from factory_sim.missions.search_phase import Seeker, settle_steps
from factory_sim.missions.working_route import SPACING_M
from factory_sim.robot import PointFollower, spline_route
from factory_sim.robot.body import AmrBody
from factory_sim.robot.lidar import Lidar, Scan
from factory_sim.robot.route import worst_span_m
from factory_sim.search import make_strategy
from factory_sim.world.footprint import FootprintChecker
from factory_sim.world.plume import Leak, field_at, make_plume
from factory_sim.world.space import scenario_space


class RouteRequest(NamedTuple):
    """What laying a route needs, copied when it is asked for: the edit it reflects
    (`version`), where the robot stands, the waypoints, and whether the route loops."""

    version: int
    here: tuple[float, float]
    waypoints: tuple[tuple[float, float], ...]
    loop: bool


class SeenLidar(Lidar):
    """The navigator's LIDAR, keeping its latest scan so the operator sees what the robot saw."""

    last: Scan | None = None

    def scan(self, segments, pose, time_s: float = 0.0) -> Scan:
        self.last = super().scan(segments, pose, time_s)
        return self.last


class PatrolSession:
    """One AMR on one scenario, advanced by `step`; every other method is an operator's action.

    `mode` is what the robot is doing: "idle", "patrol", "search" (approaching the estimate
    included), "found" or "teleop". Actions that cannot be done raise NavigationError with a
    message for the operator.
    """

    def __init__(self, scenario: ScenarioConfig, amr: AmrConfig, *, leak=None,
                 threshold: float | None = None, planner: str = "wastar",
                 search: str = "thesis", seed: int = 0, settle_s: float = SETTLE_S,
                 plume: PlumeConfig | None = None, gas: GasArrayConfig | None = None,
                 lidar: LidarConfig | None = None) -> None:
        self.scenario, self.amr = scenario, amr
        self.leak_xy = None if leak is None and scenario.leak is None else check_leak(
            scenario, scenario.leak if leak is None else leak)
        self.threshold = scenario.threshold if threshold is None else float(threshold)
        self.search_name, self.settle_s = search, settle_s
        self.plume = make_plume(plume or PlumeConfig())
        rng = np.random.default_rng(seed)
        encoder_rng, lidar_rng, gas_rng, self._strategy_rng = rng.spawn(4)
        self.pose = (float(scenario.start[0]), float(scenario.start[1]),
                     math.radians(scenario.start_heading_deg))
        self.dt_s = amr.controller.period_s
        self.follower = PointFollower(amr)
        self.body = AmrBody(scenario, amr, self.pose, encoder_rng, gas or load_gas_array(),
                            gas_rng)
        body = self.body
        self.drive, self.checker, self.sensors = body.drive, body.checker, body.sensors
        self.nav = MapNavigator(scenario, amr, lidar or load_lidar(), self.pose, lidar_rng,
                                planner=planner, margin_m=CLEARANCE_M)
        old = self.nav.lidar
        self.nav.lidar = self.lidar = SeenLidar(old.cfg, old.rng, fast=old.fast)
        self._lo = np.array(scenario.bounds_min) + EDGE_MARGIN_M
        self._hi = np.array(scenario.bounds_max) - EDGE_MARGIN_M

        n = len(self.sensors.names)
        self.steps = 0
        self.mode = "idle"
        self.raw, self.filtered = np.zeros(n), np.zeros(n)
        self.reading = 0.0
        self.detection_time_s: float | None = None
        self.detection_xy: tuple[float, float] | None = None
        self.seeker: Seeker | None = None
        self.waypoints: list[tuple[float, float]] = []
        self.loop = True
        self.route = np.empty((0, 2))
        self.route_clear = True
        self.route_version = self._laid_version = 0
        self.defer_routes = False
        self._route_checker = FootprintChecker(scenario_space(scenario), amr)
        self.twist = (0.0, 0.0)
        self.blocked = False
        self._targets: list[tuple[float, float]] = []
        self._rows = deque([[0.0, *self.pose, *([0.0] * (2 * n))]],
                           maxlen=settle_steps(settle_s, self.dt_s))

    @property
    def t_s(self) -> float:
        return self.steps * self.dt_s

    @property
    def leak(self) -> Leak | None:
        """The leak raised so far, or None for clean air."""
        return self.body.leak

    @property
    def alarm(self) -> bool:
        """Latched once the reading has crossed the threshold."""
        return self.detection_time_s is not None

    # -- the working route --------------------------------------------------------------
    def add_waypoint(self, xy) -> None:
        """Append a waypoint on the floor and outside every obstacle, within the route's
        budget; the route is rebuilt."""
        if len(self.waypoints) >= MAX_ROUTE_WAYPOINTS:
            raise NavigationError(f"a route has at most {MAX_ROUTE_WAYPOINTS} waypoints "
                                  "(limits.MAX_ROUTE_WAYPOINTS)")
        x, y = float(xy[0]), float(xy[1])
        (x0, y0), (x1, y1) = self.scenario.bounds_min, self.scenario.bounds_max
        if not (x0 < x < x1 and y0 < y < y1):
            raise NavigationError(f"waypoint ({x:.2f}, {y:.2f}) is off the floor")
        inside = [ob.name for ob in self.scenario.obstacles if ob.contains((x, y))]
        if inside:
            raise NavigationError(f"waypoint ({x:.2f}, {y:.2f}) is inside obstacle "
                                  f"{inside[0]!r}")
        self._check_span([*self.waypoints, (x, y)], self.loop)
        self.waypoints.append((x, y))
        self._rebuild_route()

    def remove_nearest(self, xy) -> None:
        """Drop the waypoint nearest to `xy` (the right click of the thesis' application)."""
        if self.waypoints:
            self.waypoints.pop(int(np.argmin([math.dist(p, xy) for p in self.waypoints])))
            self._rebuild_route()

    def reset(self) -> None:
        """Clear every waypoint; a robot on its route stops."""
        self.waypoints.clear()
        self._rebuild_route()
        if self.mode == "patrol":
            self.mode = "idle"

    def set_loop(self, loop: bool) -> None:
        self._check_span(self.waypoints, bool(loop))
        self.loop = bool(loop)
        self._rebuild_route()

    def start(self) -> None:
        """Drive the route from where the robot stands (a patrol loops round it)."""
        if not self.waypoints:
            raise NavigationError("add a waypoint first (left click on the floor)")
        if not self.defer_routes:
            self._rebuild_route()
        elif not self.route_current:
            raise NavigationError("the route is still being laid: start again")
        if len(self._targets) == 0:
            raise NavigationError("the route has no length: add a waypoint away from the robot")
        self.seeker = None
        self.mode = "patrol"

    def stop(self) -> None:
        """Stand still, dropping the route or the search under way."""
        self.seeker = None
        self.mode = "idle"

    def _check_span(self, waypoints, loop: bool) -> None:
        floor = (self.scenario.bounds_min, self.scenario.bounds_max)
        span = worst_span_m(floor, waypoints, closed=loop and bool(waypoints))
        if span > MAX_ROUTE_SPAN_M:
            raise NavigationError(f"the route would cost {span:.0f} m of spline to lay (legs x "
                                  f"longest leg); at most {MAX_ROUTE_SPAN_M:g} m "
                                  "(limits.MAX_ROUTE_SPAN_M): fewer or closer waypoints")

    def _rebuild_route(self) -> None:
        """A new route version; laid at once unless `defer_routes`."""
        self.route_version += 1
        if not self.defer_routes:
            request = self.route_request()
            self.install_route(request.version, *self.lay_route(request))

    @property
    def route_current(self) -> bool:
        """Whether the route in place reflects every edit so far."""
        return self._laid_version == self.route_version

    def route_request(self) -> RouteRequest:
        """What the latest edit asks to lay, from where the robot stands now."""
        return RouteRequest(self.route_version, tuple(self.pose[:2]), tuple(self.waypoints),
                            self.loop)

    def lay_route(self, request: RouteRequest) -> tuple[np.ndarray, bool]:
        """The sampled route `request` asks for and whether the body keeps off every obstacle
        along it (facing along the route at each sample: the thesis' application drew any
        route, so the operator is only warned). Reads only `request` and a footprint checker
        of its own, so it may run in another thread, one call at a time."""
        here, waypoints = request.here, request.waypoints
        points = [*waypoints, here] if request.loop and waypoints else list(waypoints)
        route = spline_route(here, points, SPACING_M) if points else np.empty((0, 2))
        if len(route) < 2:
            return route, True
        step = np.diff(route, axis=0)
        headings = np.arctan2(step[:, 1], step[:, 0])
        clear = not any(self._route_checker.hits((x, y, th))
                        for (x, y), th in zip(route[1:], headings, strict=True))
        return route, clear

    def install_route(self, version: int, route: np.ndarray, clear: bool) -> bool:
        """Put a laid route in place, unless an edit newer than `version` has come since
        (then a newer one is due). Returns whether it was installed."""
        if version != self.route_version:
            return False
        self.route, self.route_clear, self._laid_version = route, clear, version
        self._targets = [tuple(p) for p in self.route[1:]]
        self.follower.reset()
        return True

    # -- the leak and the operator --------------------------------------------------------
    def trigger_leak(self, xy=None, start_s: float | None = None) -> None:
        """Start the leak at `xy` (by default where the session was told it is), now or at
        `start_s` on the simulation clock; the plume is zero until then."""
        where = self.leak_xy if xy is None else xy
        self.leak_xy = check_leak(self.scenario, where, "leak")
        self.body.leak = Leak(self.leak_xy, self.t_s if start_s is None else float(start_s),
                              self.plume)

    def set_teleop(self, on: bool) -> None:
        """Hand the wheels to the operator, or take them back (the robot then stands)."""
        self.seeker = None
        self.twist = (0.0, 0.0)
        self.mode = "teleop" if on else "idle"

    def set_twist(self, forward: float, turn: float) -> None:
        """The operator's stick in [-1, 1]: forward at up to V0, turning left at up to the
        controller's maximum rate."""
        c = self.amr.controller
        self.twist = (float(np.clip(forward, -1, 1)) * c.v0_mps,
                      float(np.clip(turn, -1, 1)) * c.max_turn_rate_radps)

    # -- the 40 ms step ------------------------------------------------------------------
    def step(self) -> None:
        """Advance one control period: command, wheels, body, mapping, gas, alarm."""
        now, dt = self.t_s, self.dt_s
        cmd = self._command(now)
        before = self.pose
        after = self.body.move(*((0.0, 0.0) if cmd is None else cmd))
        self.blocked = self.mode == "teleop" and self._bumps(before, after)
        self.pose = before if self.blocked else after
        self.steps += 1
        self.body.settle(self.pose, now + dt)
        self.nav.observe(before, self.pose, now, dt)
        self.raw, self.filtered = self.body.raw, self.body.filtered
        self.reading = self.sensors.combined(self.filtered)
        self._rows.append([now + dt, *self.pose, *self.raw, *self.filtered])
        if self.reading >= self.threshold and self.detection_time_s is None:
            self.detection_time_s, self.detection_xy = now + dt, self.pose[:2]
        if self.mode == "patrol" and self.reading >= self.threshold:
            self._begin_search(now + dt)

    def _bumps(self, before, after) -> bool:
        """Whether moving to `after` pushes the body into an obstacle (one it was clear of, or
        deeper into one it was placed against), as the UDP robot's solid body is stopped."""
        return self.checker.pushes_into(before, after)

    def _command(self, now: float):
        """Wheel speeds (left, right) for this step, or None to stand."""
        if self.mode == "patrol":
            cmd = self.follower.command(self.pose, self._targets)
            if cmd.done and self.loop:
                self.follower.reset()
                cmd = self.follower.command(self.pose, self._targets)
            if cmd.done:
                self.mode = "idle"
                return None
            return cmd.v_left_mps, cmd.v_right_mps
        if self.mode == "search":
            cmd = self.seeker.command(self.pose, now, self._rows, self.reading)
            if self.seeker.phase == "done":
                self.mode = "found" if self.seeker.found else "idle"
            return None if cmd is None else (cmd.v_left_mps, cmd.v_right_mps)
        if self.mode == "teleop" and self.twist != (0.0, 0.0):
            v, omega = self.twist
            if self.drive.convention == "thesis":   # its twist turns clockwise-positive
                omega = -omega
            return self.drive.twist_to_wheel_speeds(v, omega)
        return None

    def _begin_search(self, now: float) -> None:
        strategy = make_strategy(self.search_name, self._strategy_rng)
        self.seeker = Seeker(strategy, self.nav, self.sensors, self._lo, self._hi,
                             self.settle_s, self.dt_s)
        self.seeker.begin(self.pose, self.reading, now)
        self.mode = "search" if self.seeker.phase != "done" else "idle"

    # -- what the operator sees ----------------------------------------------------------
    @property
    def targets(self) -> list[tuple[float, float]]:
        return [] if self.seeker is None else self.seeker.targets

    @property
    def estimate(self) -> tuple[float, float] | None:
        if self.seeker is None or not self.seeker.found:
            return None
        return tuple(self.seeker.strategy.estimate)

    def field(self, step_m: float) -> tuple[np.ndarray, tuple[int, int]]:
        """The leak's true concentration on a grid of `step_m` cells over the floor, row 0 at
        the south edge, and the grid's (rows, cols); zeros before the leak."""
        leak, t_s = self.leak, self.t_s      # read once: this may run beside the steps
        (x0, y0), (x1, y1) = self.scenario.bounds_min, self.scenario.bounds_max
        cols, rows = max(1, math.ceil((x1 - x0) / step_m)), max(1, math.ceil((y1 - y0) / step_m))
        if leak is None:
            return np.zeros(rows * cols), (rows, cols)
        xs = x0 + (np.arange(cols) + 0.5) * (x1 - x0) / cols
        ys = y0 + (np.arange(rows) + 0.5) * (y1 - y0) / rows
        gx, gy = np.meshgrid(xs, ys)
        values = field_at(leak, np.column_stack([gx.ravel(), gy.ravel()]), t_s)
        return values, (rows, cols)
