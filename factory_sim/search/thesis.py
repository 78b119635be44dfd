"""The thesis' gas search (§4.3, Eq. 4.15), with the stopping rule the thesis left out (§6.4.1).

Eq. 4.15: with d = Actual - Previous and d̄ = Higher - Actual, while the reading does not fall
(Z_Previous <= Z_Actual) the next target is Actual + d, or Actual + d + d̄ if a higher reading
has been seen elsewhere (Z_Higher > Z_Actual). When it falls, the robot turns to the opposite
direction: from a horizontal move to an opposite diagonal, from a diagonal to an opposite
horizontal, taking the side by where the higher reading was seen.

How the ambiguities are read here:

- Directions are the eight compass headings. "Horizontal" means along an axis of the floor
  (the thesis' robot runs "upwards in the Y axis"), "diagonal" at 45° to both.
- d has the length of the step, `step_m`: Actual - Previous gives its direction only, so a long
  Actual + d + d̄ jump does not lengthen every later step. If the robot did not move (a target
  clipped at a wall), d keeps the previous heading. For a turn, d is snapped to its nearest
  compass heading.
- The opposite diagonals of east are north-west and south-west; the opposite horizontals of
  north-east are west and south. Of the two, the one pointing more towards [x, y]_Higher is taken
  (when the reading falls Z_Higher >= Z_Previous > Z_Actual, so "greater or less" can only mean
  the side of the higher reading); a tie, the best position straight ahead or behind, is broken
  by the generator.
- Z_Higher is the highest reading so far including the current one, so Z_Higher <= Z_Actual means
  the current reading is the best.
- The first move has no previous position of the search's own. The thesis' robot "keeps going
  upwards in the Y axis" after leaving the route (§6.4.2): its d = Actual - Previous is the
  direction it was driving, so by default (`first_heading="travel"`) the first move is one step
  along the heading the caller gives (`start(..., heading_rad=)`). `first_heading="random"`
  draws one of the eight headings from the generator instead, as it does when no heading is
  given; `initial_heading` (an index 0-7 counter-clockwise from east) fixes it.

Stopping rule: the thesis lets the robot circle the peak forever (§6.4.1). Here the source is
declared once `stop_steps` readings in a row have not beaten the best by more than `min_rise`
while every one of them lay within `stop_radius_m` of the best position; the estimate is the best
position.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from .base import XY, register

#: where the first move goes: the direction of travel, or a compass heading drawn at random
FIRST_HEADINGS = ("travel", "random")
COMPASS = np.array([(math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)) for k in range(8)])


def nearest_heading(direction: np.ndarray) -> int:
    """The compass index (0-7, counter-clockwise from east) closest to `direction`."""
    return round(math.atan2(direction[1], direction[0]) / (math.pi / 4)) % 8


def opposite_choices(heading: int) -> tuple[int, int]:
    """The two headings a falling reading may turn to: the opposite diagonals of an axis heading,
    the opposite axis headings of a diagonal; both are 135° away, one on each side."""
    return (heading + 3) % 8, (heading + 5) % 8


@register("thesis")
class ThesisSearch:
    """Eq. 4.15 on compass headings of one step, declaring the source once it circles the best."""

    def __init__(self, rng: np.random.Generator, *, step_m: float = 0.3, stop_steps: int = 12,
                 stop_radius_m: float | None = None, min_rise: float = 0.5,
                 initial_heading: int | None = None, first_heading: str = "travel") -> None:
        if step_m <= 0 or stop_steps < 1:
            raise ValueError("step_m must be positive and stop_steps at least 1")
        if first_heading not in FIRST_HEADINGS:
            raise ValueError(f"first_heading: must be one of {', '.join(FIRST_HEADINGS)}, "
                             f"got {first_heading!r}")
        self.first_heading = first_heading
        self._rng = rng
        self.step_m = step_m
        self.stop_steps = stop_steps
        self.stop_radius_m = 3.0 * step_m if stop_radius_m is None else stop_radius_m
        self.min_rise = min_rise
        self._initial_heading = initial_heading
        self.found = False
        self.estimate: XY | None = None

    def start(self, position_xy: XY, reading: float, t: float,
              heading_rad: float | None = None) -> XY | None:
        here = np.asarray(position_xy, dtype=float)
        if self._initial_heading is not None:
            d = COMPASS[self._initial_heading % 8]
        elif self.first_heading == "travel" and heading_rad is not None:
            d = np.array([math.cos(heading_rad), math.sin(heading_rad)])
        else:
            d = COMPASS[int(self._rng.integers(8))]
        self.heading = nearest_heading(d)
        self._actual, self._z_actual = here, float(reading)
        self.best_xy, self.best_z = here, float(reading)
        self._recent: deque[np.ndarray] = deque(maxlen=self.stop_steps)
        self.found, self.estimate = False, None
        return _xy(here + self.step_m * d)

    def next_target(self, position_xy: XY, reading: float, t: float) -> XY | None:
        if self.found:
            return None
        previous, z_previous = self._actual, self._z_actual
        here, z = np.asarray(position_xy, dtype=float), float(reading)
        self._actual, self._z_actual = here, z
        self._remember(here, z)
        if self._circling():
            self.found, self.estimate = True, _xy(self.best_xy)
            return None
        moved = here - previous
        if np.hypot(*moved) > 1e-9:
            self.heading = nearest_heading(moved)
            d = self.step_m * moved / np.hypot(*moved)
        else:
            d = self.step_m * COMPASS[self.heading]
        if z_previous <= z:
            d_bar = self.best_xy - here
            return _xy(here + d if self.best_z <= z else here + d + d_bar)
        self.heading = self._turn(self.best_xy - here)
        return _xy(here + self.step_m * COMPASS[self.heading])

    def _remember(self, here: np.ndarray, z: float) -> None:
        if z > self.best_z + self.min_rise:
            self._recent.clear()
        else:
            self._recent.append(here)
        if z > self.best_z:
            self.best_xy, self.best_z = here, z

    def _circling(self) -> bool:
        if len(self._recent) < self.stop_steps:
            return False
        spread = np.hypot(*(np.array(self._recent) - self.best_xy).T)
        return bool(np.all(spread <= self.stop_radius_m))

    def _turn(self, towards_best: np.ndarray) -> int:
        left, right = opposite_choices(self.heading)
        lean = float(COMPASS[left] @ towards_best - COMPASS[right] @ towards_best)
        if abs(lean) < 1e-9:
            return left if self._rng.random() < 0.5 else right
        return left if lean > 0 else right


def _xy(point: np.ndarray) -> XY:
    return float(point[0]), float(point[1])
