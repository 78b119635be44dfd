"""The AMR's 40 ms control loop, its 100 ms LIDAR and its leak as simpy processes on one clock.

Every run of the AMR drives this one loop: the patrol (batch or live in the browser), a trip
through obstacles it has not seen, a drive along points, and the robot behind the UDP bridge.
Each period the loop asks its driver for wheel speeds, given the pose the robot believes (its
localization estimator's: the truth, as the thesis' SimTwo reported it, its odometry, UWB or
both fused; `localization.py`), moves the body through the period and, when the period ends,
settles it there (contacts, odometry, gas), hands the estimator the period's odometry and
ranges, and tells its step listeners. The LIDAR is a process of its own: it sweeps at its
period from the true pose at that instant, which lies on the period's motion (the wheel speeds
are constant over a period), and tells its scan listeners. A sweep due at the instant a period
ends comes first: its timeout was scheduled earlier, and simpy keeps that order. UWB ranging is
a process too, one range at a time from the true pose at its instant; the ranges wait for the
period's end. The leak is an event: the plume is zero until it.

Times are the environment's: the loop starts at the clock's time when it is made; period k
starts at k periods from there and ends one period after its start, and the LIDAR's sweeps are
a period apart, so neither clock drifts.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import simpy

from factory_sim.world.plume import Leak

from .body import AmrBody, Contact
from .drive import Pose
from .lidar import Lidar, Scan
from .localization import Estimator, make_estimator
from .uwb import Range, UwbRanger

#: a driver's answer that ends the loop before the next period
STOP = object()

Wheels = tuple[float, float]
Driver = Callable[["ControlLoop"], "Wheels | object | None"]


class ControlLoop:
    """One AMR on one simpy clock.

    `driver(loop)` is asked at the start of every period for (left, right) wheel speeds in m/s,
    None to stand, or `STOP`. `on_step` listeners are called as `fn(loop)` at the end of every
    period, in the order they were added; `on_scan` listeners as `fn(scan)`. `localization`
    chooses the pose the robot believes: an estimator's registered name ("truth", "odometry",
    "uwb", "ekf") or an estimator itself; one that uses ranges needs `ranger`, the UWB tag
    ranging from the true pose (its line of sight blocked by `segments`). `contact` is the body's
    (`body.Contact`) and may change between periods. The loop ends after `max_steps` periods
    or when the driver says `STOP`; `process` is then the event that has fired.
    """

    def __init__(self, env: simpy.Environment, body: AmrBody, *, lidar: Lidar | None = None,
                 segments=None, localization: str | Estimator = "truth",
                 ranger: UwbRanger | None = None, contact: Contact = "pass",
                 max_steps: int | None = None) -> None:
        self.estimator = make_estimator(localization, None if ranger is None else ranger.cfg)
        if self.estimator.uses_ranges and ranger is None:
            raise ValueError(f"localization {localization!r} needs UWB ranging (a ranger)")
        self.estimator.begin(body)
        self.ranger = ranger if self.estimator.uses_ranges else None
        self.ranges: list[Range] = []       # measured since the last period's end
        self.env, self.body = env, body
        self.dt = body.dt
        self.origin = env.now
        self.lidar, self.segments = lidar, segments
        self.localization = localization
        self.contact: Contact = contact
        self.max_steps = math.inf if max_steps is None else max_steps
        self.driver: Driver = _stand
        self.on_step: list[Callable[[ControlLoop], None]] = []
        self.on_scan: list[Callable[[Scan], None]] = []
        self.steps = 0
        self.time_s = self._start = self.origin
        self.wheels: Wheels | None = None   # the speeds of the period under way (None: stand)
        self.refused = False                # the last period's step was refused (`contact`)
        self.in_contact = body.start_contact
        self.before = self.after = body.pose    # the period's motion, from its start to its end
        self._leak_token = 0
        self.process: simpy.Process | None = None

    def start(self) -> simpy.Process:
        """Start the LIDAR's and the loop's processes (the LIDAR first: it sweeps at time 0)."""
        if self.lidar is not None:
            self.env.process(self._sweeps())
        if self.ranger is not None:
            self.env.process(self._ranging())
        self.process = self.env.process(self._periods())
        return self.process

    def step(self) -> None:
        """Run the clock (and all else on it) until this loop's next period has ended."""
        target = self.steps + 1
        while self.steps < target and not self.process.triggered:
            self.env.step()

    @property
    def t_s(self) -> float:
        """The loop's time: a period's start to its driver, its end to its step listeners."""
        return self.time_s

    @property
    def pose(self) -> Pose:
        """The true pose at `t_s`."""
        return self.body.pose

    @property
    def believed(self) -> Pose:
        """The pose the robot believes at `t_s`: its estimator's."""
        return self.estimator.pose

    def pose_at(self, t_s: float) -> Pose:
        """The true pose at `t_s` within the period under way, turning the short way."""
        a, b = self.before, self.after
        f = (t_s - self._start) / self.dt
        turn = math.remainder(b[2] - a[2], math.tau)
        return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * turn)

    def start_leak(self, leak: Leak | None) -> None:
        """The leak begins at its `start_s` on this clock (at once if that has passed); it
        replaces any leak not yet begun. None clears the air."""
        self._leak_token += 1
        token = self._leak_token
        if leak is None or leak.start_s <= self.env.now:
            self.body.leak = leak
            return

        def begin(_event) -> None:
            if token == self._leak_token:
                self.body.leak = leak

        self.env.timeout(leak.start_s - self.env.now).callbacks.append(begin)

    def add_obstacles(self, obstacles, segments) -> None:
        """Obstacles that appear where the robot stands now: the body touches them, the LIDAR
        sees `segments` (theirs) from now on."""
        self.body.add_obstacles(obstacles)
        if self.segments is not None:
            self.segments = np.vstack([self.segments, segments])

    def _periods(self):
        env, dt, body = self.env, self.dt, self.body
        while self.steps < self.max_steps:
            # A period begins as an event of its own, after the end of the last: a caller
            # stepping the loop (`step`) gives its orders before the driver is asked.
            yield env.timeout(0)
            self._start = self.time_s = self.origin + self.steps * dt
            wheels = self.driver(self)
            if wheels is STOP:
                return
            self.wheels = wheels
            self.before = body.pose
            self.after, stopped = body.move(*((0.0, 0.0) if wheels is None else wheels),
                                            self.contact)
            self.refused = stopped and self.contact == "refuse"
            end = self._start + dt
            yield env.timeout(end - env.now)
            self.in_contact = body.settle(self.after, end,
                                          pressed=stopped and self.contact == "stop")
            ranges, self.ranges = self.ranges, []
            self.estimator.update(body.odometry.increment, ranges, self._start, end)
            self.steps += 1
            self.time_s = end
            for listener in self.on_step:
                listener(self)

    def _sweeps(self):
        env, period = self.env, self.lidar.cfg.period_s
        t = self.origin
        while self.process is None or not self.process.triggered:
            scan = self.lidar.scan(self.segments, self.pose_at(t), t)
            for listener in self.on_scan:
                listener(scan)
            t += period
            yield env.timeout(t - env.now)

    def _ranging(self):
        env, ranger = self.env, self.ranger
        k = 0
        while self.process is None or not self.process.triggered:
            t = self.origin + k * ranger.period_s
            yield env.timeout(t - env.now)
            if self.process.triggered:
                return
            got = ranger.measure(self.pose_at(t)[:2], t, self.segments)
            if got is not None:
                self.ranges.append(got)
            k += 1


class PoseTrack:
    """The true, the odometry and the believed poses of `loop`, at its start and at every
    period's end (the rows of a drive's result)."""

    def __init__(self, loop: ControlLoop) -> None:
        self.true, self.odometry = [loop.pose], [loop.body.odometry.pose]
        self.believed = [loop.believed]
        loop.on_step.append(self._record)

    def _record(self, loop: ControlLoop) -> None:
        self.true.append(loop.pose)
        self.odometry.append(loop.body.odometry.pose)
        self.believed.append(loop.believed)


def _stand(_loop: ControlLoop) -> None:
    """The driver of a loop nobody drives yet: stand still."""
    return None
