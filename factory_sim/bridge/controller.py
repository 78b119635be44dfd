"""The reverse mode: our point follower driving a remote robot through its working route, the way
the thesis' control app drove SimTwo or the real AMR (Fig. 4.3), knowing the robot only from
the STATE datagrams it sends.

On the first STATE the route is laid as the app did it: a spline from the robot's position
through the waypoints, sampled every 0.20 m. Every STATE then gets one WHEELS reply, so the
driver keeps pace with a real-time robot and drives a lockstep one step by step. Its commands
are a session of their own (a fresh random id), so it can take over a robot another
controller, or an earlier run of this one, drove before.

The route is checked when the driver is made (waypoints on the floor, at most
`limits.MAX_ROUTE_WAYPOINTS`, a spline cost within `limits.MAX_ROUTE_SPAN_M` from anywhere on
the floor), and the gate admits only STATEs on the floor, so what a robot reports can never
make laying the route allocate more than that budget.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from factory_sim.config.amr import AmrConfig
from factory_sim.limits import MAX_ROUTE_SPAN_M, MAX_ROUTE_WAYPOINTS
from factory_sim.missions.working_route import SPACING_M
from factory_sim.robot import PointFollower, spline_route
from factory_sim.robot.route import worst_span_m

from .gate import Bounds, Gate
from .link import Link
from .peer import POLL_S
from .protocol import SCAN, SERIAL, STATE, ScanMsg, State, Wheels, encode, new_session, next_seq
from .robot import wheel_limit_mps

Floor = tuple[tuple[float, float], tuple[float, float]]


@dataclass(frozen=True)
class RemoteDriveResult:
    """A remote drive: whether the robot reached the route's end, and what the gate did.

    `trace` has one row (t, x, y, theta) per STATE admitted; `route` is the sampled spline.
    """

    reached: bool
    states: int
    scans: int
    sim_time_s: float
    final_pose: tuple[float, float, float] | None
    received: int
    accepted: int
    dropped: dict
    sent: int
    route: np.ndarray = field(repr=False)
    trace: np.ndarray = field(repr=False)
    sessions: int = 0
    drop_notes: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The scalar outcome, JSON-ready."""
        pose = None if self.final_pose is None else [round(float(v), 4) for v in self.final_pose]
        return {"mode": "controller", "reached": self.reached, "states": self.states,
                "scans": self.scans, "sim_time_s": round(self.sim_time_s, 3),
                "final_pose": pose, "route_points": len(self.route),
                "received": self.received, "accepted": self.accepted,
                "sessions": self.sessions, "dropped": dict(self.dropped),
                "drop_notes": dict(self.drop_notes), "sent": self.sent}


def check_route(floor: Floor, waypoints: Sequence[Sequence[float]]) -> list[tuple[float, float]]:
    """The waypoints as floats if the route can be laid from anywhere on `floor`; a ValueError
    in one line naming the waypoint or the limit otherwise."""
    if not waypoints:
        raise ValueError("the working route needs at least one waypoint")
    if len(waypoints) > MAX_ROUTE_WAYPOINTS:
        raise ValueError(f"the route has {len(waypoints)} waypoints; at most {MAX_ROUTE_WAYPOINTS} "
                         "(limits.MAX_ROUTE_WAYPOINTS)")
    (x0, y0), (x1, y1) = floor
    points = [(float(x), float(y)) for x, y in waypoints]
    for i, (x, y) in enumerate(points, 1):
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            raise ValueError(f"waypoint {i} ({x:g}, {y:g}) is off the floor "
                             f"[{x0:g}, {x1:g}] x [{y0:g}, {y1:g}] m")
    span = worst_span_m(floor, points)
    if span > MAX_ROUTE_SPAN_M:
        raise ValueError(f"laying the route costs {span:.0f} m of spline (legs x longest leg); "
                         f"at most {MAX_ROUTE_SPAN_M:g} m (limits.MAX_ROUTE_SPAN_M)")
    return points


class RemoteDriver:
    """The controller's side of the link without the socket: STATE and SCAN in through
    `receive`, WHEELS out through `send`.

    `floor` ((x0, y0), (x1, y1)) is where the robot drives: a STATE off it is dropped. The
    commands carry `session` (a fresh random one by default) and are numbered from
    `first_seq` on, wrapping at 2**32."""

    def __init__(self, amr: AmrConfig, waypoints: Sequence[Sequence[float]],
                 send: Callable[[bytes], None], *, peer: tuple[str, int] | None, floor: Floor,
                 session: int | None = None, first_seq: int = 1) -> None:
        self.waypoints = check_route(floor, waypoints)
        self.gate = Gate(frozenset({STATE, SCAN}), peer,
                         bounds=Bounds(floor=floor, max_wheel_mps=wheel_limit_mps(amr)))
        self.follower = PointFollower(amr)
        self.route = np.empty((0, 2))
        self.reached = False
        self.scans = 0
        self.sent = 0
        self.session = new_session() if session is None else session
        self._send = send
        self._seq = (first_seq - 1) % SERIAL
        self._laid = False
        self._targets: list[tuple[float, float]] = []
        self._rows: list[list[float]] = []

    def receive(self, data: bytes, sender: tuple[str, int] | None = None) -> bool:
        """Pass one datagram through the gate; a STATE is answered with the next command."""
        msg = self.gate.admit(data, sender)
        if isinstance(msg, ScanMsg):
            self.scans += 1
        if not isinstance(msg, State):
            return msg is not None
        self._rows.append([msg.t_s, *msg.pose])
        if not self._laid:
            self._laid = True
            self.route = spline_route(msg.pose[:2], self.waypoints, SPACING_M)
            self._targets = [tuple(p) for p in self.route[1:]] or [tuple(self.route[0])]
        cmd = self.follower.command(msg.pose, self._targets)
        self._seq = next_seq(self._seq)
        self._send(encode(Wheels(self._seq, cmd.v_left_mps, cmd.v_right_mps, msg.seq,
                                 self.session)))
        self.sent += 1
        self.reached = cmd.done
        return True

    @property
    def t_s(self) -> float:
        """The robot's clock in the latest STATE admitted (0 before any)."""
        return self._rows[-1][0] if self._rows else 0.0

    def result(self) -> RemoteDriveResult:
        trace = np.array(self._rows, dtype=float).reshape(-1, 4)
        return RemoteDriveResult(
            reached=self.reached, states=len(trace), scans=self.scans,
            sim_time_s=self.t_s,
            final_pose=tuple(trace[-1, 1:]) if len(trace) else None,
            received=self.gate.received, accepted=self.gate.accepted,
            dropped=dict(self.gate.dropped), sent=self.sent, route=self.route, trace=trace,
            sessions=self.gate.sessions, drop_notes=dict(self.gate.notes))


def serve_controller(driver: RemoteDriver, link: Link, *, max_time_s: float | None = None,
                     stop: threading.Event | None = None) -> RemoteDriveResult:
    """Drive until the route's end is reached, the robot's clock passes `max_time_s`, `stop`
    is set or Ctrl-C (which ends the run normally, with its result)."""
    limit = math.inf if max_time_s is None else max_time_s
    try:
        while not driver.reached and not (stop is not None and stop.is_set()):
            for data, sender in link.receive(POLL_S):
                driver.receive(data, sender)
                if driver.reached:
                    break
            if driver.t_s >= limit - 1e-9:
                break
    except KeyboardInterrupt:
        pass
    return driver.result()
