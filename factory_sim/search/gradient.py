"""A gradient climber: a least-squares slope from the recent readings, stepped along from the best.

Each sample adds a row to c ≈ a + g·(x - x0), fitted over the last `window` samples with x0 the
best position seen; the next target is one step from the best position along g. Moving from the
best rather than from the last point means a step that overshoots costs one sample, not a
wander downhill. The step grows after a new best and halves after a miss, so it shrinks on its
own near the peak, where every step overshoots. Headings alternate `zigzag_deg` either side of g
so the samples do not line up and leave the slope across the line undetermined.

Stopping rule: the source is declared once `patience` samples in a row bring no new best while the
step has shrunk to its floor `min_step_m` or the fitted slope is under `flat_per_m`: the readings
stopped rising, however short the step. The estimate is the maximum of a quadratic fitted to the
samples within `fit_radius_m` of the best, or the best position if that maximum lies more than half
the radius away. A stall where the quadratic is no cap at all is noise on a faint slope, not a
source: the step is reset and the climb goes on from the best in a random heading. The robot then
drives to the estimate before declaring it, so it ends its search at the source rather than a step
beside it.
"""

from __future__ import annotations

import math

import numpy as np

from .base import XY, Samples, register


def fit_gradient(points: np.ndarray, readings: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """The slope g of the least-squares plane c ≈ a + g·(x - x0); zero where it is undetermined
    (lstsq's minimum-norm answer for collinear points)."""
    design = np.column_stack((np.ones(len(points)), points - x0))
    coef, *_ = np.linalg.lstsq(design, readings, rcond=None)
    return coef[1:]


def quadratic_peak(points: np.ndarray, readings: np.ndarray, x0: np.ndarray) -> np.ndarray | None:
    """The maximum of the least-squares quadratic through the samples, relative to x0; None
    without enough samples or when the fit is not a cap (Hessian not negative definite)."""
    if len(points) < 8:
        return None
    dx, dy = (points - x0).T
    design = np.column_stack((np.ones_like(dx), dx, dy, dx * dx, dx * dy, dy * dy))
    if np.linalg.matrix_rank(design) < 6:
        return None
    coef, *_ = np.linalg.lstsq(design, readings, rcond=None)
    hessian = np.array([[2 * coef[3], coef[4]], [coef[4], 2 * coef[5]]])
    if np.any(np.linalg.eigvalsh(hessian) >= 0):
        return None
    return np.linalg.solve(hessian, -coef[1:3])


@register("gradient")
class GradientSearch:
    """Least-squares gradient ascent from the best sample, with a self-shrinking step."""

    def __init__(self, rng: np.random.Generator, *, step_m: float = 0.8, max_step_m: float = 1.2,
                 min_step_m: float = 0.1, window: int = 8, grow: float = 1.25,
                 shrink: float = 0.5, zigzag_deg: float = 20.0, flat_per_m: float = 0.3,
                 patience: int = 6, fit_radius_m: float = 2.0) -> None:
        if not 0 < min_step_m <= step_m <= max_step_m or window < 3 or not 0 < shrink < 1:
            raise ValueError("need 0 < min_step_m <= step_m <= max_step_m, window >= 3 and "
                             "0 < shrink < 1")
        self._rng = rng
        self.initial_step_m, self.max_step_m, self.min_step_m = step_m, max_step_m, min_step_m
        self.window, self.grow, self.shrink = window, grow, shrink
        self.zigzag_rad = math.radians(zigzag_deg)
        self.flat_per_m, self.patience, self.fit_radius_m = flat_per_m, patience, fit_radius_m
        self.found = False
        self.estimate: XY | None = None

    def start(self, position_xy: XY, reading: float, t: float) -> XY | None:
        self.samples = Samples(position_xy, reading)
        self.step_m = self.initial_step_m
        self._since_best = 0
        self._side = 1.0
        self._closing = False
        # Two probes at right angles give the first fit its three non-collinear points.
        self._probe = float(self._rng.uniform(0.0, 2.0 * math.pi))
        self.found, self.estimate = False, None
        return self._from_best(self._probe)

    def next_target(self, position_xy: XY, reading: float, t: float) -> XY | None:
        if self.found or self._closing:
            self.found = True
            return None
        here = np.asarray(position_xy, dtype=float)
        if self.samples.add(position_xy, reading):
            self._since_best = 0
            self.step_m = min(self.step_m * self.grow, self.max_step_m)
        else:
            self._since_best += 1
            self.step_m = max(self.step_m * self.shrink, self.min_step_m)
        if len(self.samples) == 2:
            return self._from_best(self._probe + math.pi / 2)
        g = fit_gradient(*self.samples.arrays(self.window), self.samples.best_xy)
        slope = float(np.hypot(*g))
        stalled = self._since_best >= self.patience
        if stalled and (self.step_m <= self.min_step_m or slope < self.flat_per_m):
            peak = self._peak()
            if peak is None:
                # Stalled without a cap around the best: noise on a faint slope, not a source.
                self.step_m, self._since_best = self.initial_step_m, 0
                return self._from_best(float(self._rng.uniform(0.0, 2.0 * math.pi)))
            self.estimate = peak
            if np.hypot(*(np.asarray(self.estimate) - here)) <= self.min_step_m:
                self.found = True
                return None
            self._closing = True
            return self.estimate
        self._side = -self._side
        return self._from_best(math.atan2(g[1], g[0]) + self._side * self.zigzag_rad)

    def _from_best(self, heading_rad: float) -> XY:
        target = self.samples.best_xy + self.step_m * np.array((math.cos(heading_rad),
                                                        math.sin(heading_rad)))
        return float(target[0]), float(target[1])

    def _peak(self) -> XY | None:
        pts, zs = self.samples.arrays()
        best = self.samples.best_xy
        near = np.hypot(*(pts - best).T) <= self.fit_radius_m
        peak = quadratic_peak(pts[near], zs[near], best)
        if peak is None:
            return None
        if np.hypot(*peak) > self.fit_radius_m / 2:
            return float(best[0]), float(best[1])
        return float(best[0] + peak[0]), float(best[1] + peak[1])
