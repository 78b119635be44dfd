"""Parts arriving by schedule: read from a CSV of times and types, or drawn from rates that
change through the shift, and fed into the incoming warehouse as slots free up.

Each arrival is an order: it may carry a due time, by which its part should be in the outgoing
warehouse (`shift_kpis.tardiness` scores it).
"""

from __future__ import annotations

import csv
import io
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from factory_sim.config import ConfigError
from factory_sim.config.layout import RateConfig
from factory_sim.config.yamlsafe import read_text
from factory_sim.limits import MAX_ARRIVALS, MAX_ARRIVALS_FILE_BYTES
from factory_sim.parts import PartType

#: what the `type` column may say, in any case
TYPE_NAMES = {"r": PartType.RAW, "raw": PartType.RAW, "g": PartType.SEMI,
              "semi": PartType.SEMI, "b": PartType.PROCESSED, "processed": PartType.PROCESSED}
COLUMNS = ("time_s", "type", "due_s")
#: a stream of its own for drawing arrivals from rates, so that the same seed gives the same
#: demand whatever the fleet does with it (fleet sizes compared on common random numbers)
RATES_STREAM = 1


@dataclass(frozen=True)
class Arrival:
    """A part of `type` arriving `t` seconds into the shift, due by `due` (None: no due time)."""

    t: float
    type: PartType
    due: float | None = None


def read_arrivals(path: str | Path, shift_s: float) -> tuple[Arrival, ...]:
    """The arrivals of a CSV with a header row `time_s,type[,due_s]`; a ConfigError names the
    file, the line and the field of the first bad value."""
    path = str(path)
    text = read_text(path, MAX_ARRIVALS_FILE_BYTES, "MAX_ARRIVALS_FILE_BYTES")
    with io.StringIO(text, newline="") as f:
        rows = csv.reader(f)
        header = next(rows, None)
        names = [h.strip().lower() for h in header] if header else []
        if names[:2] != ["time_s", "type"] or names[2:] not in ([], ["due_s"]):
            raise ConfigError(f"header: {','.join(names)!r} is not time_s,type or "
                              "time_s,type,due_s", file=path, line=1, field="header")
        arrivals: list[Arrival] = []
        for row in rows:
            line = rows.line_num
            if not row or (len(row) == 1 and not row[0].strip()):
                continue
            if len(row) > len(names):
                raise ConfigError(f"{len(row)} fields, the header has {len(names)}",
                                  file=path, line=line)
            if len(arrivals) == MAX_ARRIVALS:
                raise ConfigError(f"more than MAX_ARRIVALS = {MAX_ARRIVALS:,} arrivals",
                                  file=path, line=line)
            arrivals.append(_arrival(row + [""] * (len(names) - len(row)), path, line, shift_s,
                                     arrivals[-1].t if arrivals else 0.0))
    return tuple(arrivals)


def _arrival(row: list[str], path: str, line: int, shift_s: float, previous: float) -> Arrival:
    def fail(name: str, problem: str) -> ConfigError:
        return ConfigError(f"{name}: {problem}", file=path, line=line, field=name)

    t = _seconds(row[0], fail, "time_s")
    if not 0 <= t <= shift_s:
        raise fail("time_s", f"{row[0].strip()} s is outside the shift (0 to {shift_s:g} s)")
    if t < previous:
        raise fail("time_s", f"{row[0].strip()} s is before the line above ({previous:g} s): "
                   "sort the arrivals by time")
    ptype = TYPE_NAMES.get(row[1].strip().lower())
    if ptype is None:
        raise fail("type", f"{row[1].strip()!r} is not a part type (R raw, G semi, B processed)")
    due = None
    if len(row) > 2 and row[2].strip():
        due = _seconds(row[2], fail, "due_s")
        if due < t:
            raise fail("due_s", f"{row[2].strip()} s is before the part arrives ({t:g} s)")
    return Arrival(t, ptype, due)


def _seconds(text: str, fail, name: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise fail(name, f"{text.strip()!r} is not a number of seconds") from None
    if not math.isfinite(value):
        raise fail(name, f"{text.strip()} is not a finite number of seconds")
    return value


def arrivals_from_rates(rates: Sequence[RateConfig], shift_s: float,
                        seed: int) -> tuple[Arrival, ...]:
    """Poisson arrivals of each type at its rate, each rate holding until the next one starts;
    a ValueError if they would draw more than MAX_ARRIVALS (checked before drawing)."""
    ends = [r.from_h * 3600.0 for r in rates[1:]] + [shift_s]
    spans = [(r, min(r.from_h * 3600.0, shift_s), min(end, shift_s))
             for r, end in zip(rates, ends, strict=True)]
    expected = sum((b - a) / 3600.0 * (r.raw_per_h + r.semi_per_h + r.processed_per_h)
                   for r, a, b in spans)
    if expected > MAX_ARRIVALS:
        raise ValueError(f"rates: they draw about {expected:,.0f} arrivals, more than "
                         f"MAX_ARRIVALS = {MAX_ARRIVALS:,}")
    rng = np.random.default_rng((seed, RATES_STREAM))
    drawn: list[Arrival] = []
    for rate, a, b in spans:
        for ptype, per_h in ((PartType.RAW, rate.raw_per_h), (PartType.SEMI, rate.semi_per_h),
                             (PartType.PROCESSED, rate.processed_per_h)):
            t = a
            while per_h > 0:
                t += float(rng.exponential(3600.0 / per_h))
                if t >= b:
                    break
                drawn.append(Arrival(t, ptype))
    return tuple(sorted(drawn, key=lambda x: (x.t, x.type)))


def with_due_times(arrivals: Sequence[Arrival], due_after_s: float | None) -> tuple[Arrival, ...]:
    """Every arrival without a due time of its own given one `due_after_s` after it arrives."""
    if due_after_s is None:
        return tuple(arrivals)
    return tuple(a if a.due is not None else Arrival(a.t, a.type, a.t + due_after_s)
                 for a in arrivals)


class ScheduledFeed:
    """Puts scheduled parts into the plant's incoming slots: an arrival takes the first free
    slot in layout order, or joins a queue (`backlog`) that restocks a slot `restock_s` after it
    is emptied. `due` maps each part placed to its due time."""

    def __init__(self, plant, arrivals: Sequence[Arrival], restock_s: float):
        self.plant, self.restock_s = plant, restock_s
        self.order = {p.name: i for i, p in enumerate(plant.floor.places_of_kind("incoming"))}
        self.free = sorted(self.order, key=self.order.get)
        self.backlog: deque[Arrival] = deque()
        self.due: dict[int, float] = {}
        plant.env.process(self._arrive(arrivals))

    def _arrive(self, arrivals: Sequence[Arrival]):
        env = self.plant.env
        for arrival in arrivals:
            if arrival.t > env.now:
                yield env.timeout(arrival.t - env.now)
            if self.free:
                self._place(arrival, self.free.pop(0))
            else:
                self.backlog.append(arrival)

    def emptied(self, place: str) -> None:
        """An AGV took the part of incoming slot `place`."""
        self.plant.env.process(self._restock(place))

    def _restock(self, place: str):
        yield self.plant.env.timeout(self.restock_s)
        if self.backlog:
            self._place(self.backlog.popleft(), place)
        else:
            self.free.append(place)
            self.free.sort(key=self.order.get)

    def _place(self, arrival: Arrival, place: str) -> None:
        part = self.plant.add_part(arrival.type, place)
        if arrival.due is not None:
            self.due[part.id] = arrival.due
        self.plant.notify()
