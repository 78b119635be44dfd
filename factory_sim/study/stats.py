"""Confidence intervals for a study's groups of runs: a mean, or a rate of yes/no outcomes."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

#: the two-sided 95 % normal quantile
Z95 = 1.959964


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float, float]:
    """The rate k/n with its Wilson score interval, which stays inside [0, 1] and is honest
    for small n and rates near 0 or 1, where the normal interval is not."""
    if n == 0:
        return math.nan, math.nan, math.nan
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return p, centre - half, centre + half


def t_interval(values) -> tuple[float, float, float]:
    """The mean of the values that are not None with its 95 % Student-t interval
    (NaN bounds for fewer than two values)."""
    v = np.asarray([x for x in values if x is not None], dtype=float)
    if v.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(v.mean())
    if v.size < 2:
        return mean, math.nan, math.nan
    half = float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return mean, mean - half, mean + half


def clip_interval(est, low: float = -math.inf,
                  high: float = math.inf) -> tuple[float, float, float]:
    """An estimate with its bounds clipped to [low, high], the values the quantity can take: a
    t interval is symmetric and runs below 0 for a non-negative quantity with few, spread
    values, which no run can give. The mean is left alone; NaN bounds stay NaN."""
    m, lo, hi = est
    return m, lo if math.isnan(lo) else max(lo, low), hi if math.isnan(hi) else min(hi, high)


def format_interval(est, digits: int = 2, scale: float = 1.0) -> str:
    """'m [lo, hi]', 'm' without bounds, '-' without a value."""
    m, lo, hi = (x * scale for x in est)
    if math.isnan(m):
        return "-"
    if math.isnan(lo):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"
