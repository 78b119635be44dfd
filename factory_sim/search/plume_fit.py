"""Source-term estimation: fit the plume's shape to the readings and drive to its centre.

A diffusing puff or Eq. 4.14's plane source reads c = A·exp(-|x - s|² / L) around the source s,
so log c is an isotropic quadratic in position: log c = a + b·x + c·y + d·(x² + y²) with
d = -1/L < 0 and s = -(b, c) / (2·d). A weighted least-squares fit of that quadratic to the
settled readings gives the source from a handful of samples, whatever A and L are (the amount,
the diffusivity and the time are unknown to the robot). The errors of the readings are mostly
proportional to them (the sensors' lag and gains), so every log reading weighs the same; readings
at the ADC's ceiling are left out (they say only "at least"), as are those near zero, and so is
the reading that started the search, taken on the move and lagging behind the robot.

Until the fit is a cap (d < 0) the robot climbs: two probes at right angles, then steps up the
plane gradient of the samples (the same least-squares slope the gradient strategy uses), longer
after each rise. Once it is a cap it goes straight to the fitted centre, at most `max_jump_m`
at a time, refits with the sample it takes there, and declares the source when it stands within
`tolerance_m` of a centre that moved less than that between fits. A fit whose centre lies
farther than `max_range_m` from the best sample is not trusted (a nearly flat cap) and the robot
climbs instead. The estimate is the last fitted centre. This is a strong strategy for plumes of
that shape (the `thesis` and `point2d` models); in a steady wind the plume is not isotropic and
the fit only guides the climb.
"""

from __future__ import annotations

import math

import numpy as np

from .base import XY, Samples, register
from .gradient import fit_gradient

#: readings at or above this are the ADC's ceiling, below `FLOOR` mostly noise
CEILING, FLOOR = 99.0, 0.5


def fit_log_quadratic(points: np.ndarray, readings: np.ndarray) -> np.ndarray | None:
    """The centre of the isotropic quadratic fitted to log readings, or None without a cap."""
    keep = (readings > FLOOR) & (readings < CEILING)
    if keep.sum() < 4:
        return None
    pts, z = points[keep], readings[keep]
    origin = pts.mean(axis=0)
    dx, dy = (pts - origin).T
    design = np.column_stack((np.ones_like(dx), dx, dy, dx * dx + dy * dy))
    if np.linalg.matrix_rank(design) < 4:
        return None
    coef, *_ = np.linalg.lstsq(design, np.log(z), rcond=None)
    if coef[3] >= 0:
        return None
    return origin - coef[1:3] / (2 * coef[3])


@register("plume_fit")
class PlumeFitSearch:
    """Fit the plume's log-quadratic shape to the samples and go to its centre."""

    def __init__(self, rng: np.random.Generator, *, probe_m: float = 0.8, step_m: float = 1.0,
                 max_step_m: float = 2.0, max_jump_m: float = 3.0, max_range_m: float = 8.0,
                 tolerance_m: float = 0.25, ring_m: float = 0.35, max_gap_deg: float = 180.0,
                 max_samples: int = 40) -> None:
        if not 0 < tolerance_m < probe_m <= step_m <= max_step_m <= max_jump_m:
            raise ValueError("need 0 < tolerance_m < probe_m <= step_m <= max_step_m "
                             "<= max_jump_m")
        self._rng = rng
        self.probe_m, self.initial_step_m, self.max_step_m = probe_m, step_m, max_step_m
        self.max_jump_m, self.max_range_m, self.tolerance_m = max_jump_m, max_range_m, tolerance_m
        self.ring_m, self.max_gap_deg, self.max_samples = ring_m, max_gap_deg, max_samples
        self.found = False
        self.estimate: XY | None = None

    def start(self, position_xy: XY, reading: float, t: float) -> XY | None:
        here = np.asarray(position_xy, dtype=float)
        self.samples = Samples(position_xy, reading)
        self.step_m = self.initial_step_m
        self._centre: np.ndarray | None = None
        self._ring: list[XY] = []
        self._ringed = False
        self._probe = float(self._rng.uniform(0.0, 2.0 * math.pi))
        self.found, self.estimate = False, None
        return self._towards(here, self._probe, self.probe_m)

    def next_target(self, position_xy: XY, reading: float, t: float) -> XY | None:
        if self.found:
            return None
        here = np.asarray(position_xy, dtype=float)
        if self.samples.add(position_xy, reading):
            self.step_m = min(self.step_m * 1.5, self.max_step_m)
        else:
            self.step_m = self.initial_step_m
        if len(self.samples) == 2:
            return self._towards(self.samples.points[0], self._probe + math.pi / 2, self.probe_m)
        pts, zs = self.samples.arrays()
        best = self.samples.best_xy
        centre = fit_log_quadratic(pts[1:], zs[1:])
        if centre is not None and math.dist(centre, best) <= self.max_range_m:
            moved = math.inf if self._centre is None else math.dist(centre, self._centre)
            self._centre = centre
            self.estimate = (float(centre[0]), float(centre[1]))
            if self._ring:
                return self._ring.pop()
            settled = math.dist(here, centre) <= self.tolerance_m and moved <= self.tolerance_m
            if settled and not self._ringed and self._one_sided(pts[1:], centre):
                self._ringed = True
                self._ring = self._ring_round(centre)
                return self._ring.pop()
            if settled or len(self.samples) >= self.max_samples:
                self.found = True
                return None
            gap = math.dist(here, centre)
            if gap <= self.max_jump_m:
                return self.estimate
            heading = math.atan2(centre[1] - here[1], centre[0] - here[0])
            return self._towards(here, heading, self.max_jump_m)
        if len(self.samples) >= self.max_samples:
            self.found, self.estimate = True, (float(best[0]), float(best[1]))
            return None
        g = fit_gradient(pts[-6:], zs[-6:], best)
        heading = (math.atan2(g[1], g[0]) if np.hypot(*g) > 0
                   else float(self._rng.uniform(0.0, 2.0 * math.pi)))
        return self._towards(best, heading, self.step_m)

    def _one_sided(self, points: np.ndarray, centre: np.ndarray) -> bool:
        """Whether the samples near the centre leave a gap of more than `max_gap_deg` in the
        directions they were taken from."""
        offsets = points - centre
        near = np.hypot(*offsets.T) <= 3 * self.ring_m
        if near.sum() < 3:
            return True
        angles = np.sort(np.arctan2(offsets[near, 1], offsets[near, 0]))
        gaps = np.diff(np.append(angles, angles[0] + 2 * math.pi))
        return bool(gaps.max() > math.radians(self.max_gap_deg))

    def _ring_round(self, centre: np.ndarray) -> list[XY]:
        """Samples on a small triangle round the centre, taken last to first: readings lag
        behind the robot, so samples that all came from one side pull the fit towards it, and
        samples from every side cancel that pull."""
        turn = float(self._rng.uniform(0.0, 2.0 * math.pi))
        return [self._towards(centre, turn + k * 2.0 * math.pi / 3.0, self.ring_m)
                for k in range(3)]

    @staticmethod
    def _towards(origin: np.ndarray, heading_rad: float, distance_m: float) -> XY:
        return (float(origin[0] + distance_m * math.cos(heading_rad)),
                float(origin[1] + distance_m * math.sin(heading_rad)))
