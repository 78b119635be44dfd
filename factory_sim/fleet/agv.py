"""One floor-level AGV as a simpy process: drive routes edge by edge, pick, read, drop."""

from __future__ import annotations

from typing import TYPE_CHECKING

from factory_sim.fleet.dispatch import Job
from factory_sim.plant import Part

if TYPE_CHECKING:
    from factory_sim.fleet.operation import FleetRun


class Agv:
    """A vehicle of the fleet. `node` is None while it waits off the field (in its start area)."""

    def __init__(self, ident: int, run: FleetRun, start_node: str):
        self.id = ident
        self.run_ = run
        self.start_node = start_node
        self.node: str | None = None
        self.carrying: Part | None = None
        self.order: Job | None = None
        self.idle = True
        self.distance_m = 0.0
        self.busy_s = 0.0
        self.wait_s = 0.0

    def process(self):
        """The AGV's life: take a job, do it step by step, and wait for the plant to change when
        idle.

        Driving is done here rather than in a generator of its own: every edge is a simpy event,
        and each generator between the clock and this loop would be resumed at every one.
        """
        run = self.run_
        env, traffic, route_of, blocked = run.env, run.traffic, run.router.route, run.blocked
        timeout, append, me, start_node = env.timeout, run.log.append, self.id, self.start_node
        while True:
            job = self._next_job()
            if job is None:
                self.idle = True
                yield run.plant.changed
                continue
            self.idle = False
            began = env.now
            for step in self._steps(job):
                if not isinstance(step, str):   # a manoeuvre: stand at the dock that long
                    yield timeout(step)
                    continue
                entering = self.node is None
                src = start_node if entering else self.node
                if src == step and not entering:
                    continue
                route = route_of(src, step)
                ends_open = step != start_node   # a route back to the start leaves the field
                now = env.now
                start = traffic.request(me, route, now, ends_open)
                if start is None:
                    blocked.add(me)
                    while (start := traffic.request(me, route, env.now, ends_open)) is None:
                        yield traffic.changed
                    blocked.discard(me)
                    now = env.now
                if start > now:
                    append((now, "wait", me, src, start))
                    self.wait_s += start - now
                    yield timeout(start - now)
                    now = env.now
                if entering:
                    append((start, "enter", me, src))
                self.node = step   # from here on the AGV stands for its (claimed) destination
                for here, there, depart, arrive in route.legs:
                    until = start + arrive
                    append((start + depart, "move", me, here, there, until))
                    delay = until - now
                    if delay <= 0.0:
                        delay = 0.0
                    yield timeout(delay)
                    now += delay   # the clock's own sum, so no need to ask it
                self.distance_m += route.length_m
                if not ends_open:
                    append((env.now, "exit", me, step))
                    self.node = None
            self.busy_s += env.now - began

    def _next_job(self) -> Job | None:
        """An order given while idle, if it still applies; else whatever dispatch assigns."""
        run = self.run_
        order, self.order = self.order, None
        if order is not None and order.source != self.node:
            run.release(order.dest)   # the AGV has left that dock already
            order = None
        return order or run.assign(self)

    def _steps(self, job: Job):
        """What a job takes, as it unfolds: a node to drive to, or the seconds of a manoeuvre.

        Each step is taken by `process` before the next is asked for, so what follows a step
        sees the plant as that step left it.
        """
        run, agv, plant = self.run_, self.run_.agv, self.run_.plant
        leave_s = agv.leave_dock_s
        if job.kind == "leave":
            yield job.dest
            run.release(job.dest)
            return
        yield job.source
        part = plant.contents[job.source]
        dest = job.dest
        if dest is None:
            yield agv.rfid_read_s
            plant.read(part, self.id)
            dest = run.book_destination(self, job.source, part)
            if dest is None:    # nowhere to take it yet: leave it, its type is now known
                yield leave_s
                self.distance_m += agv.back_off_m
                run.release(job.source)
                return
        yield agv.magnet_s
        self.carrying = plant.take(job.source, self.id)
        yield leave_s
        self.distance_m += agv.back_off_m
        run.release(job.source)
        yield dest
        yield agv.magnet_s
        plant.put(self.carrying, dest, self.id)
        self.carrying = None
        yield leave_s
        self.distance_m += agv.back_off_m
        run.release(dest)
