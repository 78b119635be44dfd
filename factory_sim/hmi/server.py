"""The control application's server: one session stepped in real time, streamed to browsers.

One asyncio loop owns the session, so it is never changed by two things at once: a clock task
steps the session by the simulated time the real-time factor asks for and sends every browser a
state frame 25 times a second (at once after an operator's action, so a key press shows within
a tick); each browser's messages are validated and applied between ticks. Work that grows with
what a browser asks runs in worker threads on copies or on parts the steps never touch, so no
browser can stall the frames or the handshakes of the others: laying the route (`routes`, one
at a time, edits coalesced), the gas field (one request in flight per browser, as each
browser's messages are handled in turn) and competition rounds. Errors in a message or an
action are answered to that browser; an error inside the simulation stops its clock until a
restart and is reported, and the server carries on.
"""

from __future__ import annotations

import asyncio
import json
import logging
import time
from collections import deque
from collections.abc import Callable

from websockets.asyncio.server import ServerConnection, broadcast, serve
from websockets.exceptions import ConnectionClosed

from factory_sim.competition import RoundError
from factory_sim.missions.navigate import NavigationError

from . import messages
from .competition_view import choices, round_frames
from .fleet_view import FleetView
from .protocol import ProtocolError, parse
from .routes import RouteLayer
from .session import PatrolSession
from .webpage import Gate, load_static

TICK_S = 0.02
FRAME_S = 0.04
#: a teleop twist not renewed within this long is dropped (a lost key-up must not run away)
DEADMAN_S = 0.5
#: map messages at most this often: a new scan can change the map ten times a second
MAP_EVERY_S = 0.5
#: beyond this many steps in one tick the clock gives up catching up (the machine is too slow)
MAX_STEPS_PER_TICK = 50
#: incoming frames larger than this close the connection (the protocol refuses > 4 kB itself)
MAX_FRAME_BYTES = 65536
#: the driven path a browser that connects late is sent (20 minutes at 40 ms)
TRAIL_POINTS = 30000

log = logging.getLogger("factory_sim.hmi")


class ControlServer:
    """The session, its clock and the browsers watching it.

    `make_session` builds a fresh session (at start and on `restart`); the AGVs of its
    scenario's fleet are shown beside it. `seed` is the competition rounds' seed.
    """

    def __init__(self, make_session: Callable[[], PatrolSession], *, speed: float = 1.0,
                 seed: int = 0) -> None:
        self.make_session = make_session
        self.session = self._adopt(make_session())
        self.routes = RouteLayer(lambda: self.session, self._route_laid)
        self.speed, self.seed = float(speed), seed
        self.paused = self.failed = False
        self.clients: set[ServerConnection] = set()
        self._path: list[tuple[float, float]] = []
        self._trail: deque[tuple[float, float]] = deque(maxlen=TRAIL_POINTS)
        self._sent_scan = self._sent_map = None
        self._map_at = 0.0
        self._last_drive = 0.0
        self._prompt = False
        self._competition = choices()

    def _adopt(self, session: PatrolSession) -> PatrolSession:
        """A session whose routes the server lays off the loop, given the scenario's working
        route as its waypoints (laid by `routes` once the loop runs); its route as a message."""
        session.defer_routes = True
        try:
            for xy in session.scenario.route:
                session.add_waypoint(xy)
        except NavigationError as err:   # a route beyond the browser's budget: as far as it fits
            log.warning("the scenario's route is cut short: %s", err)
        self._route_text = json.dumps(messages.route(session), separators=(",", ":"))
        fleet = session.model.fleet
        self.fleet = None if fleet is None else FleetView(fleet)
        return session

    def _route_laid(self, text: str) -> None:
        self._route_text = text
        self._broadcast_text(text)
        self._prompt = True

    async def run(self, host: str, port: int, *, loopback: bool,
                  ready: Callable[[str, int], None]) -> None:
        """Serve until cancelled; `ready(host, port)` is called once the socket is bound."""
        gate = Gate(load_static(), loopback)
        async with serve(self._connected, host, port, process_request=gate,
                         max_size=MAX_FRAME_BYTES, logger=log) as server:
            bound = server.sockets[0].getsockname()
            ready(host, bound[1])
            self.routes.request()   # the scenario's route, if it has one
            await self._clock()

    # -- the clock -----------------------------------------------------------------------
    async def _clock(self) -> None:
        last = last_frame = time.monotonic()
        debt = 0.0
        while True:
            await asyncio.sleep(TICK_S)
            now = time.monotonic()
            if self.failed:
                last = now
                continue
            try:
                if not self.paused:
                    debt += (now - last) * self.speed
                    steps = int(debt / self.session.dt_s + 1e-9)
                    debt = 0.0 if steps > MAX_STEPS_PER_TICK else debt - steps * self.session.dt_s
                    self._advance(min(steps, MAX_STEPS_PER_TICK))
                self._deadman(now)
                if self._prompt or now - last_frame >= FRAME_S:
                    self._prompt = False
                    last_frame = now
                    self._send_frame(now)
            except Exception:
                log.exception("the simulation failed; it stands until restarted")
                self.failed = True
                self._broadcast({"type": "error", "about": "simulation",
                                 "message": "the simulation failed: restart it"})
            last = now

    def _advance(self, steps: int) -> None:
        for _ in range(steps):
            self.session.step()
            self._path.append(self.session.pose[:2])
            self._trail.append(self.session.pose[:2])

    def _deadman(self, now: float) -> None:
        s = self.session
        if s.mode == "teleop" and s.twist != (0.0, 0.0) and now - self._last_drive > DEADMAN_S:
            s.set_twist(0.0, 0.0)

    def _send_frame(self, now: float) -> None:
        s = self.session
        scan = s.last_scan if s.last_scan is not self._sent_scan else None
        self._sent_scan = s.last_scan
        fleet = None if self.fleet is None else self.fleet.frame()
        frame = messages.state(s, path=self._path, scan=scan, paused=self.paused,
                               speed=self.speed, fleet=fleet)
        self._path = []
        self._broadcast(frame)
        if s.nav.occupied is not self._sent_map and now - self._map_at >= MAP_EVERY_S:
            self._sent_map, self._map_at = s.nav.occupied, now
            self._broadcast(messages.grid(s))

    def _hello(self) -> dict:
        return messages.hello(self.session, self._competition,
                              None if self.fleet is None else self.fleet.drawing())

    def _broadcast(self, message: dict) -> None:
        self._broadcast_text(json.dumps(message, separators=(",", ":")))

    def _broadcast_text(self, text: str) -> None:
        broadcast(self.clients, text)

    # -- the browsers --------------------------------------------------------------------
    async def _connected(self, ws: ServerConnection) -> None:
        self.clients.add(ws)
        try:
            s = self.session
            trail = messages.state(s, path=list(self._trail), scan=None, paused=self.paused,
                                   speed=self.speed)
            for text in (json.dumps(self._hello()), self._route_text,
                         json.dumps(messages.grid(s)), json.dumps(trail)):
                await ws.send(text)
            async for data in ws:
                reply = await self._handle(data)
                if reply is not None:
                    await ws.send(json.dumps(reply))
        except ConnectionClosed:
            pass
        finally:
            self.clients.discard(ws)

    async def _handle(self, data: str | bytes) -> dict | None:
        """Apply one message; the reply for the sender, if any (an error, a field, a round)."""
        try:
            msg = parse(data)
        except ProtocolError as err:
            return {"type": "error", "about": "message", "message": str(err)}
        kind = msg["type"]
        try:
            if kind == "competition":
                return await self._competition_round(msg)
            if kind == "field":
                return await asyncio.to_thread(messages.gas_field, self.session)
            if kind == "start":
                await self._start(msg["loop"])
                return None
            self._apply(kind, msg)
        except (NavigationError, RoundError) as err:
            return {"type": "error", "about": kind, "message": str(err)}
        except Exception:
            log.exception("%s failed", kind)
            return {"type": "error", "about": kind, "message": f"{kind} failed on the server"}
        self._prompt = True
        return None

    def _apply(self, kind: str, msg: dict) -> None:
        s = self.session
        if kind == "drive":
            self._last_drive = time.monotonic()
            if s.mode != "teleop":
                raise NavigationError("drive: switch teleoperation on first")
            s.set_twist(msg["forward"], msg["turn"])
        elif kind == "pause":
            self.paused = msg["paused"]
        elif kind == "speed":
            self.speed = float(msg["factor"])
        elif kind == "restart":
            self.session = self._adopt(self.make_session())
            self.failed = False
            self._path, self._sent_scan, self._sent_map = [], None, None
            self._trail.clear()
            self._broadcast(self._hello())
            self._broadcast_text(self._route_text)
            self._broadcast(messages.grid(self.session))
            self.routes.request()
        else:
            self._operate(kind, msg)
            if not self.session.route_current:
                self.routes.request()

    async def _start(self, loop: bool) -> None:
        """Lay the route from where the robot stands, then drive it."""
        self.session.set_loop(loop)
        await self.routes.settled()
        self.session.start()
        self._prompt = True

    def _operate(self, kind: str, msg: dict) -> None:
        s = self.session
        if kind == "add_waypoint":
            s.add_waypoint((msg["x"], msg["y"]))
        elif kind == "remove_waypoint":
            s.remove_nearest((msg["x"], msg["y"]))
        elif kind == "reset":
            s.reset()
        elif kind == "stop":
            s.stop()
        elif kind == "leak":
            s.trigger_leak(None if msg["x"] is None else (msg["x"], msg["y"]))
        elif kind == "teleop":
            s.set_teleop(msg["on"])

    async def _competition_round(self, msg: dict) -> dict:
        frames = await asyncio.to_thread(round_frames, msg["round"], msg["boxes"], msg["agvs"],
                                         msg["rules"], msg["start"], self.seed)
        return {"type": "competition", **frames}
