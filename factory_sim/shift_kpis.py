"""The KPIs a planner reads off a shift, worked out from its event log: tardiness of orders,
throughput hour by hour, parts queued at the machines over time, and how often each lane was
driven. The log is the one source, so a saved log (`--events`) gives the same numbers."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from factory_sim.floor import Floor

#: the seconds between two samples of the queues in a result (the plot reads the same samples)
QUEUE_SAMPLE_S = 60.0


@dataclass(frozen=True)
class Tardiness:
    """Orders with a due time: how many, how many were late (delivered after their due time, or
    not delivered and due before the shift ended: their tardiness counts to the end, a lower
    bound), and the mean (over all orders) and largest tardiness in seconds."""

    orders: int
    late: int
    open: int
    mean_s: float
    max_s: float

    @property
    def late_share(self) -> float:
        return self.late / self.orders if self.orders else 0.0


def delivery_times(records: Sequence[tuple], floor: Floor) -> dict[int, float]:
    """Part id -> when it was dropped in the outgoing warehouse."""
    kind_of = {name: p.kind for name, p in floor.places.items()}
    return {r[3]: r[0] for r in records if r[1] == "drop" and kind_of[r[4]] == "outgoing"}


def tardiness(due: Mapping[int, float], delivered: Mapping[int, float], end_s: float,
              unplaced: Sequence[float] = ()) -> Tardiness:
    """Score orders (part id -> due time) against when their parts were delivered; `unplaced`:
    the due times of orders whose parts never reached the floor."""
    late = open_ = 0
    total = worst = 0.0
    orders = [*due.items(), *((None, d) for d in unplaced)]
    for part, due_s in orders:
        done = delivered.get(part)
        if done is None:
            open_ += 1
        by = (end_s if done is None else done) - due_s
        if by > 0:
            late += 1
            total += by
            worst = max(worst, by)
    return Tardiness(len(orders), late, open_, total / len(orders) if orders else 0.0,
                     worst)


def throughput_per_hour(delivered: Mapping[int, float], end_s: float) -> tuple[float, ...]:
    """Parts delivered in each hour of the shift; a last, shorter hour is scaled to a rate."""
    hours = max(1, math.ceil(end_s / 3600.0 - 1e-9))
    counts = [0.0] * hours
    for t in delivered.values():
        counts[min(hours - 1, int(t // 3600.0))] += 1
    last = end_s - 3600.0 * (hours - 1)
    return (*counts[:-1], counts[-1] * 3600.0 / last)


#: queue name -> what it counts, in the order drawn
QUEUES = {"backlog": "arrived, waiting for an incoming slot",
          "incoming": "in incoming slots",
          "A_in": "in machine A", "A_out": "done at machine A, waiting for an AGV",
          "B_in": "in machine B", "B_out": "done at machine B, waiting for an AGV"}


def queue_series(records: Sequence[tuple], floor: Floor, end_s: float,
                 arrival_times: Sequence[float] = ()) -> dict[str, tuple[float, ...]]:
    """Parts in each queue (`QUEUES`) every QUEUE_SAMPLE_S from 0 to `end_s`, under `t_s`.

    `arrival_times`: when scheduled parts arrived; each part record is the next of them taking
    a slot, so the backlog is those arrived minus those placed."""
    queue_of = {}
    for m in floor.machines:
        queue_of[m.input], queue_of[m.output] = f"{m.type}_in", f"{m.type}_out"
    for p in floor.places_of_kind("incoming"):
        queue_of[p.name] = "incoming"
    changes: list[tuple[float, str, int]] = [(t, "backlog", 1) for t in arrival_times]
    for r in records:
        kind = r[1]
        if kind == "part":
            changes.append((r[0], "incoming", 1))
            if arrival_times:
                changes.append((r[0], "backlog", -1))
        elif kind == "pick":
            changes.append((r[0], queue_of[r[4]], -1))
        elif kind == "drop" and r[4] in queue_of:
            changes.append((r[0], queue_of[r[4]], 1))
        elif kind == "process":
            changes += [(r[0], queue_of[r[4]], -1), (r[0], queue_of[r[5]], 1)]
    changes.sort(key=lambda c: c[0])
    samples = int(end_s // QUEUE_SAMPLE_S) + 1
    series = {name: [0] * samples for name in QUEUES}
    now = dict.fromkeys(QUEUES, 0)
    k = 0
    for i in range(samples):
        t = i * QUEUE_SAMPLE_S
        while k < len(changes) and changes[k][0] <= t:
            now[changes[k][1]] += changes[k][2]
            k += 1
        for name in QUEUES:
            series[name][i] = now[name]
    return {"t_s": tuple(i * QUEUE_SAMPLE_S for i in range(samples)),
            **{name: tuple(v) for name, v in series.items()}}


def lane_use(records: Sequence[tuple], end_s: float) -> tuple[tuple[str, str, int], ...]:
    """How often each lane (either way) was entered by the end of the shift, busiest first."""
    use = Counter(tuple(sorted((r[3], r[4]))) for r in records
                  if r[1] == "move" and r[0] <= end_s)
    return tuple((u, v, n) for (u, v), n in sorted(use.items(), key=lambda e: (-e[1], e[0])))
