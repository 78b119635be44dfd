"""The interface every gas search strategy meets, and the registry that picks one by name.

A strategy is told where the robot is and what it reads each time the robot reaches the target
the strategy last gave, and answers with the next target. It owns its state and its randomness
(a numpy Generator passed in), so a run is reproducible from its seed.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Protocol

import numpy as np

from factory_sim.registry import Registry

XY = tuple[float, float]


class SearchStrategy(Protocol):
    """A source seeker: samples in, targets out, and a verdict once it believes it has the source.

    `start` takes the first sample (the reading that triggered the search) and returns the first
    target; a strategy that starts from the robot's direction of travel (the thesis' Eq. 4.15)
    also takes it as a keyword `heading_rad` (see `start_search`).
    `next_target` takes the sample at the target just reached (or wherever the robot is
    when the caller asks) and returns the next target, or None once the search is over. `found`
    and `estimate` hold the verdict: whether the strategy declared the source, and where.
    """

    found: bool
    estimate: XY | None

    def start(self, position_xy: XY, reading: float, t: float) -> XY | None: ...

    def next_target(self, position_xy: XY, reading: float, t: float) -> XY | None: ...


StrategyFactory = Callable[..., SearchStrategy]
#: search strategies by name; a module of strategies may be reloaded (see `Registry`)
STRATEGIES: Registry[StrategyFactory] = Registry("search strategy")
#: class decorator: make a strategy available under a name in `STRATEGIES`
register = STRATEGIES.register


def start_search(strategy: SearchStrategy, position_xy: XY, reading: float, t: float,
                 heading_rad: float | None = None) -> XY | None:
    """`strategy.start`, handing it the heading the robot was driving when its `start` takes
    a `heading_rad`: the others, written before the keyword existed, keep working."""
    if heading_rad is not None and "heading_rad" in inspect.signature(strategy.start).parameters:
        return strategy.start(position_xy, reading, t, heading_rad=heading_rad)
    return strategy.start(position_xy, reading, t)


def make_strategy(strategy: str | StrategyFactory, rng: np.random.Generator,
                  **params: float) -> SearchStrategy:
    """The strategy `strategy` (a registered name or a factory itself), built with `rng` and
    its keyword parameters; an unknown name is a one-line ConfigError."""
    return STRATEGIES.resolve(strategy)(rng, **params)


class Samples:
    """The samples a strategy has taken (positions and readings, in order) and the best one."""

    def __init__(self, position_xy: XY, reading: float) -> None:
        here = np.asarray(position_xy, dtype=float)
        self.points, self.readings = [here], [float(reading)]
        self.best_xy, self.best_z = here, float(reading)

    def __len__(self) -> int:
        return len(self.points)

    def add(self, position_xy: XY, reading: float) -> bool:
        """Record a sample; True when it is a new best."""
        here, z = np.asarray(position_xy, dtype=float), float(reading)
        self.points.append(here)
        self.readings.append(z)
        if z > self.best_z:
            self.best_xy, self.best_z = here, z
            return True
        return False

    def arrays(self, last: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The positions (N, 2) and readings (N,) of the last `last` samples (all by default)."""
        start = 0 if last is None else -last
        return np.array(self.points[start:]), np.array(self.readings[start:])
