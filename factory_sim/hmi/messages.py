"""What the control application sends the browser: plain JSON-ready dicts built from a session.

Numbers are rounded to what a display can show (millimetres, 0.01 on the gas scale), distances
with no return are null, and occupancy grids travel bit-packed in base64, row 0 at the south
edge, so a 20 x 12 m floor's map is 12 kB rather than a list of 100,000 booleans.
"""

from __future__ import annotations

import base64
import math

import numpy as np

from factory_sim.limits import MAX_FIELD_CELLS
from factory_sim.robot.lidar import hits_world

from .camera import COLUMNS, FOV_DEG, forward_view
from .protocol import SPEED_RANGE, VERSION
from .session import PatrolSession

#: the gas field's cell for display: coarse enough to send in one message, fine for a heat map
#: (coarser where the floor would need more than `limits.MAX_FIELD_CELLS`)
FIELD_STEP_M = 0.1


def _r(value: float, digits: int = 3) -> float | None:
    return round(float(value), digits) if math.isfinite(value) else None


def _points(xy, digits: int = 3) -> list[list[float]]:
    return [[round(float(x), digits), round(float(y), digits)] for x, y in xy]


def _packed(grid: np.ndarray) -> str:
    return base64.b64encode(np.packbits(grid.astype(bool), axis=None).tobytes()).decode()


def hello(session: PatrolSession, competition: dict, fleet: dict | None = None) -> dict:
    """Everything that does not change while the session runs: the floor, its working route
    and AGVs' guide lines (`fleet_view.FleetView.drawing`, or None), robot and sensors."""
    sc = session.scenario
    return {
        "type": "hello", "v": VERSION,
        "scenario": {"name": sc.name, "bounds_min": list(sc.bounds_min),
                     "bounds_max": list(sc.bounds_max), "start": list(sc.start),
                     "obstacles": [[list(p) for p in ob.vertices()] for ob in sc.obstacles],
                     "leak": None if session.leak_xy is None else list(session.leak_xy),
                     "route": _points(sc.route)},
        "fleet": fleet,
        "robot": {"name": session.amr.name, "length_m": session.amr.length_m,
                  "width_m": session.amr.width_m},
        "sensors": list(session.sensors.names), "threshold": session.threshold,
        "dt_s": session.dt_s, "camera": {"fov_deg": FOV_DEG, "columns": COLUMNS},
        "speed_range": list(SPEED_RANGE), "competition": competition,
    }


def route(session: PatrolSession) -> dict:
    """The session's route as `route_message` says it."""
    return route_message(session.waypoints, session.route, session.loop, session.route_clear)


def route_message(waypoints, route_xy, loop: bool, clear: bool) -> dict:
    """The waypoints, the route as the follower will drive it (the sampled spline), and whether
    the robot's body keeps clear of the obstacles along it."""
    return {"type": "route", "waypoints": _points(waypoints), "route": _points(route_xy),
            "loop": loop, "clear": clear}


def grid(session: PatrolSession) -> dict:
    """The robot's map: cells its LIDAR hit often enough, and those grown by its radius."""
    frame = session.nav.frame
    return {"type": "map", "origin": list(frame.origin), "resolution_m": frame.resolution_m,
            "shape": list(frame.shape), "occupied": _packed(session.nav.occupied),
            "blocked": _packed(session.nav.grid)}


def gas_field(session: PatrolSession) -> dict:
    """The true concentration over the floor, one byte per cell (0-100 scaled to 0-255)."""
    (x0, y0), (x1, y1) = session.scenario.bounds_min, session.scenario.bounds_max
    step = max(FIELD_STEP_M, math.sqrt((x1 - x0) * (y1 - y0) / MAX_FIELD_CELLS))
    values, shape = session.field(step)
    data = np.clip(np.rint(values * 2.55), 0, 255).astype(np.uint8)
    return {"type": "field", "shape": list(shape), "active": session.leak is not None,
            "data": base64.b64encode(data.tobytes()).decode()}


def state(session: PatrolSession, *, path, scan, paused: bool, speed: float,
          fleet: dict | None = None) -> dict:
    """One frame: pose, mode, gas, the path driven since the last frame, the new LIDAR scan's
    hits (or null when there is none), the camera view, the search so far, and the AGVs
    (`fleet_view.FleetView.frame`, or null when the scenario has none)."""
    s = session
    leak_on = s.leak is not None and s.t_s >= s.leak.start_s
    view = forward_view(s.segments, s.pose, s.leak.source_xy if leak_on else None)
    hits = None if scan is None else _points(hits_world(scan)[::2], 2)
    return {
        "type": "state", "t": round(s.t_s, 3), "mode": s.mode, "paused": paused,
        "speed": speed, "pose": [_r(s.pose[0], 4), _r(s.pose[1], 4), _r(s.pose[2], 4)],
        "reading": _r(s.reading, 2), "threshold": s.threshold, "alarm": s.alarm,
        "detection": None if s.detection_time_s is None else {
            "t": round(s.detection_time_s, 3), "xy": _points([s.detection_xy])[0]},
        "raw": [_r(v, 2) for v in s.raw], "filtered": [_r(v, 2) for v in s.filtered],
        "path": _points(path), "lidar": hits,
        "camera": {"ranges": [_r(v) for v in view.ranges_m],
                   "leak": None if view.leak is None else [_r(v) for v in view.leak]},
        "targets": _points(s.targets),
        "estimate": None if s.estimate is None else _points([s.estimate])[0],
        "leak": None if s.leak is None else {"xy": list(s.leak.source_xy),
                                             "start_s": round(s.leak.start_s, 3),
                                             "active": leak_on},
        "collisions": s.collisions, "replans": s.nav.replans, "blocked": s.blocked,
        "fleet": fleet,
    }
