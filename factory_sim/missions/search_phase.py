"""The patrol's search phase, stepped: asked for one wheel command per 40 ms step.

Targets come from the strategy and are driven with `MapNavigator`; at each the robot stands
`settle_s` and the strategy gets the reading corrected for the sensors' lag; once the strategy
declares the source the robot drives to its estimate. Held as state between steps so that the
batch patrol (`patrol.run_patrol`) and the operator's live application run the same search.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import islice

import numpy as np

from factory_sim.robot.gas import GasArray
from factory_sim.search.base import SearchStrategy, start_search

from .explore import MapNavigator


def settle_steps(settle_s: float, dt_s: float) -> int:
    """How many of the last rows the lag-corrected reading is fitted over."""
    return max(2, round(settle_s / dt_s))


def settled_reading(sensors: GasArray, rows: np.ndarray) -> float:
    """The combined reading of a robot standing still, corrected for the sensors' lag.

    Standing still, each sensor's level follows y(t) = c + (y0 - c)·exp(-t / tau) towards its
    final value c, so c = y + tau·dy/dt at any instant: the slope is fitted over the samples
    taken while standing, tau is the rise or the decay constant by the slope's sign. `rows` are
    trace rows (t, x, y, theta, raw..., filtered...).
    """
    n_sensors = len(sensors.names)
    t = rows[:, 0] - rows[:, 0].mean()
    filtered = rows[:, 4 + n_sensors:4 + 2 * n_sensors]
    slope = t @ (filtered - filtered.mean(axis=0)) / (t @ t)
    taus = np.array([s.rise_tau_s if k > 0 else s.decay_tau_s
                     for s, k in zip(sensors.config.sensors, slope, strict=True)])
    fitted_end = filtered.mean(axis=0) + slope * t[-1]
    final = np.clip(fitted_end + taus * slope, 0.0, 100.0)
    return sensors.combined(final)


class Seeker:
    """One search: `begin` with the reading that raised the alarm, then `command` every step.

    `phase` is "search" (driving to a target), "approach" (to the declared estimate) or "done".
    `lo` and `hi` are the corners targets are clipped to. `command` answers the navigator's
    wheel command, or None while the robot stands (settling at a target, or the search over).
    """

    def __init__(self, strategy: SearchStrategy, nav: MapNavigator, sensors: GasArray,
                 lo: np.ndarray, hi: np.ndarray, settle_s: float, dt_s: float) -> None:
        self.strategy, self.nav, self.sensors = strategy, nav, sensors
        self.lo, self.hi = lo, hi
        self.settle_s = settle_s
        self.settle_steps = settle_steps(settle_s, dt_s)
        self.phase = "search"
        self.targets: list[tuple[float, float]] = []
        self.found_time_s: float | None = None
        self._settled_at: float | None = None

    @property
    def found(self) -> bool:
        return bool(self.strategy.found and self.found_time_s is not None)

    def begin(self, pose, reading: float, now: float) -> None:
        """Take the reading that crossed the threshold and head for the first target (a
        strategy that asks is told the heading the robot was driving)."""
        first = start_search(self.strategy, pose[:2], reading, now, heading_rad=pose[2])
        self.phase = self._go_to(pose, first)

    def command(self, pose, now: float, rows: Sequence, reading: float):
        """The command for the step starting at `now`; `rows` are the trace rows so far (at
        least the last `settle_steps`), `reading` the last combined filtered reading."""
        if self.phase == "done":
            return None
        cmd = self.nav.command(pose)
        if cmd is None and self.phase == "approach":
            self.found_time_s, self.phase = now, "done"
            return None
        if cmd is None and self.settle_s > 0 and self._settled_at is None:
            self._settled_at = now + self.settle_s
        if cmd is None and (self._settled_at is None or now >= self._settled_at - 1e-9):
            self._settled_at = None
            sample = reading if self.settle_s <= 0 else settled_reading(
                self.sensors, _last(rows, self.settle_steps))
            target = self.strategy.next_target(pose[:2], sample, now)
            if target is None and self.strategy.found:
                self.found_time_s = now
            self.phase = self._go_to(pose, target)
            if self.phase == "done":
                return None
            cmd = self.nav.command(pose)
            if cmd is None and self.settle_s > 0:
                self._settled_at = now + self.settle_s
        return cmd

    def _go_to(self, pose, target) -> str:
        if target is None:
            if not self.strategy.found or self.strategy.estimate is None:
                return "done"
            target, phase = self.strategy.estimate, "approach"
        else:
            phase = "search"
        goal = tuple(float(v) for v in np.clip(np.asarray(target, dtype=float), self.lo, self.hi))
        self.targets.append(goal)
        self.nav.set_goal(pose, goal)
        return phase


def _last(rows: Sequence, n: int) -> np.ndarray:
    """The last `n` rows as an array, from a list or a deque alike."""
    return np.array(list(islice(reversed(rows), n))[::-1])
