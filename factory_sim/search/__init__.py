"""Gas source search: strategies that lead a robot up a plume, and a harness that scores them."""

from . import gradient, plume_fit, thesis
from .base import STRATEGIES, XY, SearchStrategy, make_strategy, register
from .harness import SearchOutcome, run_search

__all__ = [
    "STRATEGIES",
    "XY",
    "SearchOutcome",
    "SearchStrategy",
    "gradient",
    "make_strategy",
    "plume_fit",
    "register",
    "run_search",
    "thesis",
]
