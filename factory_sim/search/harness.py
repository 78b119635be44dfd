"""An obstacle-free bench for search strategies: a point robot on an open floor, no planner.

The robot drives straight to each target at `speed_mps`, its target clipped to the floor, and the
robot's position is tracked every `sample_period_s` along the way, to measure how close it came to
the source. The strategy is given only the sensor sample taken on arrival at each target (the plume
plus Gaussian noise, clipped to the 0-100 scale), as the thesis' MATLAB search was. Reaching a
target takes at least one sample period, so a strategy that keeps asking for the spot it stands on
still spends time and meets the time cap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..world.plume import SCALE_MAX, Leak, field_at
from .base import XY, StrategyFactory, make_strategy, start_search

SUCCESS_APPROACH_M = 0.5
SUCCESS_ERROR_M = 1.0


def is_success(found: bool, source_error_m: float | None, min_distance_m: float) -> bool:
    """The verdict on a search: the robot came within 0.5 m of the source and declared it
    within 1.0 m of the truth."""
    return bool(found and source_error_m is not None and source_error_m <= SUCCESS_ERROR_M
                and min_distance_m <= SUCCESS_APPROACH_M)


@dataclass(frozen=True)
class SearchOutcome:
    """What a search did: whether and when it declared the source, how well, and at what cost.

    `success` is the bench's verdict: the robot came within 0.5 m of the source and declared it
    within 1.0 m of the truth before the time cap.
    """

    found: bool
    found_time_s: float | None
    estimate: XY | None
    source_error_m: float | None
    min_distance_to_source_m: float
    path_length_m: float
    targets: tuple[XY, ...]
    success: bool


def run_search(strategy_name: str | StrategyFactory, leak: Leak, start_xy: XY,
               bounds: tuple[float, float, float, float], rng: np.random.Generator, *,
               time_cap_s: float = 300.0, noise_std: float = 0.5, speed_mps: float = 0.267,
               sample_period_s: float = 0.1, params: dict[str, float] | None = None,
               heading_rad: float | None = None) -> SearchOutcome:
    """Run one search by `strategy_name` (a registered name, or a strategy factory itself) from
    `start_xy` on the floor `bounds` = (x_min, y_min, x_max, y_max).

    The clock starts at the leak's start; `time_cap_s` is counted from there. `heading_rad` is
    the direction the robot was driving when the search began (None: it stood). `rng` seeds both the
    strategy and the sensor noise, so one seed gives one outcome.
    """
    strategy_rng, noise_rng = rng.spawn(2)
    strategy = make_strategy(strategy_name, strategy_rng, **(params or {}))
    low, high = np.array(bounds[:2], dtype=float), np.array(bounds[2:], dtype=float)
    source = np.asarray(leak.source_xy, dtype=float)

    def read(points: np.ndarray, t_s: float) -> np.ndarray:
        clean = field_at(leak, points, t_s)
        return np.clip(clean + noise_rng.normal(0.0, noise_std, len(clean)), 0.0, SCALE_MAX)

    here, elapsed = np.asarray(start_xy, dtype=float), 0.0
    min_distance = float(np.hypot(*(here - source)))
    path_length = 0.0
    targets: list[XY] = []
    target = start_search(strategy, _xy(here), float(read(here[None], leak.start_s)[0]),
                          leak.start_s, heading_rad)
    while target is not None and elapsed < time_cap_s:
        goal = np.clip(np.asarray(target, dtype=float), low, high)
        targets.append(_xy(goal))
        length = float(np.hypot(*(goal - here)))
        full = max(1, math.ceil(length / (speed_mps * sample_period_s)))
        steps = min(full, math.ceil((time_cap_s - elapsed) / sample_period_s))
        path = here + (np.arange(1, steps + 1) / full)[:, None] * (goal - here)
        min_distance = min(min_distance, float(np.min(np.hypot(*(path - source).T))))
        path_length += float(np.hypot(*(path[-1] - here)))
        elapsed += steps * sample_period_s
        here = path[-1]
        if steps < full:
            break
        t_s = leak.start_s + elapsed
        target = strategy.next_target(_xy(here), float(read(here[None], t_s)[0]), t_s)

    found = strategy.found and elapsed <= time_cap_s
    estimate = strategy.estimate if found else None
    error = None if estimate is None else float(np.hypot(*(np.asarray(estimate) - source)))
    success = is_success(found, error, min_distance)
    return SearchOutcome(found=found, found_time_s=elapsed if found else None, estimate=estimate,
                         source_error_m=error, min_distance_to_source_m=min_distance,
                         path_length_m=path_length, targets=tuple(targets), success=success)


def _xy(point: np.ndarray) -> XY:
    return float(point[0]), float(point[1])
