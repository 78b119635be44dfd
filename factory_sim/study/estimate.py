"""How long a study's missing runs will take, from a few of them timed on this machine: its
kinds differ a thousandfold in cost (a round in milliseconds, a patrol in seconds) and a run's
parameters (fleet size, hours) move it again, so a timed sample beats any fixed cost per kind."""

from __future__ import annotations

import time
from dataclasses import dataclass

from factory_sim.limits import DRY_RUN_SAMPLE_S, DRY_RUN_SAMPLES

from .runs import execute
from .spec import Run


@dataclass(frozen=True)
class Estimate:
    """`seconds` of wall time for `pending` runs on `workers`, from `sampled` runs timed at
    `mean_s` each."""

    seconds: float
    pending: int
    sampled: int
    mean_s: float
    workers: int

    def describe(self) -> str:
        if not self.pending:
            return "nothing left to run"
        return (f"about {_duration(self.seconds)} for {self.pending} runs on "
                f"{self.workers} workers, estimated from {self.sampled} sample "
                f"run{'s' if self.sampled != 1 else ''} timed here ({self.mean_s:.2g} s each "
                "on average, not stored)")


def estimate(kind: str, pending: list[Run], workers: int) -> Estimate:
    """Time up to `DRY_RUN_SAMPLES` of `pending`, spread over the plan (a fleet sweep's small
    and large fleets alike) and from its middle outwards, so that a costly kind's one or two
    samples are typical runs, stopping once `DRY_RUN_SAMPLE_S` went to them; scale their mean
    to every pending run shared among `workers` (at most one run each at a time)."""
    if not pending:
        return Estimate(0.0, 0, 0, 0.0, workers)
    n = min(DRY_RUN_SAMPLES, len(pending))
    spread = [i * len(pending) // n for i in range(n)]
    sample = [pending[i] for i in sorted(spread, key=lambda i: abs(2 * i - len(pending) + 1))]
    walls: list[float] = []
    start = time.perf_counter()
    for run in sample:
        walls.append(execute(kind, run.inputs, run.seed)[2])
        if time.perf_counter() - start >= DRY_RUN_SAMPLE_S:
            break
    mean = sum(walls) / len(walls)
    used = max(1, min(workers, len(pending)))
    return Estimate(mean * len(pending) / used, len(pending), len(walls), mean, used)


def _duration(seconds: float) -> str:
    """'40 s', '3 min', '2.5 h'."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"
