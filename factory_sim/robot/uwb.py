"""The Pozyx UWB tag ranging to fixed anchors (thesis §4.1.2, pp. 62-64).

The tag measures its time of flight to one anchor at a time, round-robin, so each anchor is
ranged at the device's rate divided by their number. A range is the true distance plus
Gaussian noise; where the straight line to the anchor crosses an obstacle the signal arrives
late (non-line-of-sight), so the range is longer and noisier. Walls and machines are the
LIDAR's segments (`world.raycast`), so what blocks the laser blocks the radio. `ControlLoop`
asks for each range at its instant on the clock, from the true pose then.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from factory_sim.config.uwb import UwbConfig
from factory_sim.world.raycast import cast

#: a line of sight ends this short of its anchor, so an anchor hung on a wall is not hidden by
#: the wall it hangs on
_ANCHOR_CLEARANCE_M = 1e-6


@dataclass(frozen=True)
class Range:
    """One UWB range: when it was measured, to which anchor (its index and position), the
    distance reported, and whether its line of sight was blocked (the simulation knows; an
    estimator must not look)."""

    t_s: float
    anchor: int
    anchor_xy: tuple[float, float]
    range_m: float
    nlos: bool


class UwbRanger:
    """The tag and `anchors` ((N, 2) metres), drawing noise from `rng`.

    Every range draws the same two numbers (a dropout uniform, a normal deviate) whether or not it
    is lost or blocked, so a run's noise does not shift when the map changes.
    """

    def __init__(self, cfg: UwbConfig, anchors, rng: np.random.Generator) -> None:
        self.cfg = cfg
        self.anchors = np.asarray(anchors, dtype=float).reshape(-1, 2)
        self.period_s = 1.0 / cfg.rate_hz
        self._rng = rng
        self._next = 0

    def line_of_sight(self, xy, anchor: int, segments) -> bool:
        """Whether the straight line from `xy` to anchor `anchor` crosses no segment."""
        if segments is None or len(segments) == 0:
            return True
        ax, ay = self.anchors[anchor]
        dx, dy = ax - xy[0], ay - xy[1]
        dist = math.hypot(dx, dy)
        if dist <= _ANCHOR_CLEARANCE_M:
            return True
        hit = cast(segments, xy, [math.atan2(dy, dx)], dist - _ANCHOR_CLEARANCE_M)
        return not math.isfinite(hit[0])

    def measure(self, xy, t_s: float, segments=None) -> Range | None:
        """The next anchor's range from the tag at `xy` at time `t_s`, or None if it is lost."""
        anchor = self._next
        self._next = (anchor + 1) % len(self.anchors)
        lost, deviate = self._rng.random(), self._rng.standard_normal()
        if lost < self.cfg.dropout:
            return None
        ax, ay = self.anchors[anchor]
        true = math.hypot(ax - xy[0], ay - xy[1])
        clear = self.line_of_sight(xy, anchor, segments)
        cfg = self.cfg
        measured = (true + cfg.sigma_m * deviate if clear
                    else true + cfg.nlos_bias_m + cfg.nlos_sigma_m * deviate)
        return Range(t_s, anchor, (float(ax), float(ay)), max(measured, 0.0), not clear)
