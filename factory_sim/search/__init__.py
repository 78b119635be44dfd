"""Gas source search: strategies that lead a robot up a plume, and a harness that scores them."""

from . import gradient, plume_fit, thesis
from .base import STRATEGIES, XY, SearchStrategy, make_strategy, register
from .harness import SearchOutcome, run_search

#: the strategy a patrol searches with unless told another: the most successful of the shipped
#: ones over the 100 scenarios of benchmarks/bench_search.py (plume_fit 83 %, gradient 81 %,
#: thesis 74 %; docs/sensing.md), and the fastest and closest to the source of them
DEFAULT_STRATEGY = "plume_fit"

__all__ = [
    "DEFAULT_STRATEGY",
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
