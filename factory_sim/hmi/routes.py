"""Laying the session's route off the event loop, so one operator clicking many far-apart
waypoints cannot stall the frames, the other browsers or a new handshake.

At most one route is being laid at a time, in a worker thread. An edit made while one is being
laid only marks the route out of date: when the worker is done, one more lay, from the latest
waypoints, covers every edit made meanwhile, so a flood of edits costs a few lays, not one
each. The work of each is bounded by the session (`limits.MAX_ROUTE_WAYPOINTS`,
`limits.MAX_ROUTE_SPAN_M`), and the route message is serialised in the worker too.
"""

from __future__ import annotations

import asyncio
import json
import logging
from collections.abc import Callable

from factory_sim.missions.navigate import NavigationError

from . import messages
from .session import PatrolSession, RouteRequest

log = logging.getLogger("factory_sim.hmi")


class RouteLayer:
    """Keeps the route of whichever session `current()` returns up to date; `publish(text)`
    sends each route message laid for it (a JSON text) to the browsers."""

    def __init__(self, current: Callable[[], PatrolSession],
                 publish: Callable[[str], None]) -> None:
        self._current = current
        self._publish = publish
        self._task: asyncio.Task | None = None
        self.lays = 0

    def request(self) -> None:
        """Make sure the current session's latest edit gets laid (now or after the lay under
        way)."""
        if self._task is None or self._task.done():
            self._task = asyncio.create_task(self._run())

    async def settled(self) -> None:
        """Wait until the current session's route reflects every edit so far."""
        while not self._current().route_current:
            self.request()
            if not await asyncio.shield(self._task):
                raise NavigationError("the route could not be laid (see the server's log)")

    async def _run(self) -> bool:
        while not (session := self._current()).route_current:   # a restart may change it
            request = session.route_request()
            try:
                route, clear, text = await asyncio.to_thread(_lay, session, request)
            except Exception:
                log.exception("laying the route failed")
                return False
            self.lays += 1
            if session.install_route(request.version, route, clear) and \
                    session is self._current():
                self._publish(text)
        return True


def _lay(session: PatrolSession, request: RouteRequest):
    route, clear = session.lay_route(request)
    message = messages.route_message(request.waypoints, route, request.loop, clear)
    return route, clear, json.dumps(message, separators=(",", ":"))
