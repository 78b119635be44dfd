"""Robot@Factory Lite rounds 1-3: the arrangements each round allows, the 10-minute slot, and
the 2019 and 2022 scoring."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cache
from operator import itemgetter

import numpy as np

from factory_sim.audit import body_overlaps, part_violations
from factory_sim.config.layout import DelayConfig, LayoutConfig
from factory_sim.config.robot import AgvConfig
from factory_sim.config.shipped import agv_for_layout, load_layout
from factory_sim.errors import FactorySimError
from factory_sim.fleet.model import FloorModel, SeededGenerator
from factory_sim.floor import Floor
from factory_sim.parts import PLACEMENTS_TO_FINISH, PartType, boxes_text, parse_boxes
from factory_sim.results import EventLog, RunResult
from factory_sim.routes.table_router import table_router_for

R, G, B = PartType.RAW, PartType.SEMI, PartType.PROCESSED
#: the part types each round may contain [rules]
ROUND_TYPES = {1: (B,), 2: (G, B), 3: (R, G, B)}
#: the part types a round must contain: round 2 a semi-processed part ("semi-processed boxes
#: are going to be present", thesis §3.1.1), round 3 one of each type ("in the third round all
#: three types of boxes are introduced", thesis §3.3.3; "Round 3: all three types",
#: RAF_LITE_FACTS.md; the thesis team's real round 3 had a raw, a semi and a processed part).
#: A floor with fewer incoming slots than that holds as many different types as it has slots.
ROUND_NEEDS = {1: (), 2: (G,), 3: (R, G, B)}
RULES = ("2019", "2022")
SLOT_S = 600.0
#: the thesis team's best times on the real field, FNR 2019 (Table 6.1)
THESIS_BEST_S = {1: 120.57, 2: 228.80, 3: 178.00}


#: where the AGVs' routes come from: the router's search, or the firmware's route tables
ROUTE_SOURCES = ("router", "tables")


class RoundError(FactorySimError, ValueError):
    """A round asked for with options the rules do not allow."""


def arrangements(round_no: int, slots: int = 4) -> list[str]:
    """Every arrangement a round allows (`ROUND_NEEDS`), in lexicographic order."""
    letters = "".join(t.letter for t in ROUND_TYPES[round_no])
    out = ["".join(c) for c in itertools.product(letters, repeat=slots)]
    return [a for a in out if _meets_needs(round_no, slots, set(a))]


def _meets_needs(round_no: int, slots: int, letters: set[str]) -> bool:
    """Whether an arrangement of these letters holds the parts its round must contain."""
    needs = {t.letter for t in ROUND_NEEDS[round_no]}
    return len(letters & needs) >= min(len(needs), slots)


@cache
def check_boxes(round_no: int, boxes: str, slots: int) -> tuple[PartType, ...]:
    """Validate an arrangement against the round's rules; RoundError says what is wrong.

    Cached: a round simulates in a fraction of a millisecond, and arrangements repeat."""
    if round_no not in ROUND_TYPES:
        raise RoundError(f"round: {round_no} is not a round (use 1, 2 or 3)")
    try:
        types = parse_boxes(boxes)
    except ValueError as err:
        raise RoundError(f"boxes: {err}") from None
    if len(types) != slots:
        raise RoundError(f"boxes: {boxes!r} has {len(types)} parts; the field has {slots} "
                         "incoming slots")
    allowed = ROUND_TYPES[round_no]
    extra = [t for t in types if t not in allowed]
    if extra:
        raise RoundError(f"boxes: round {round_no} has no {extra[0].name.lower()} parts "
                         f"(allowed: {''.join(t.letter for t in allowed)})")
    if round_no == 2 and PartType.SEMI not in types:
        raise RoundError(f"boxes: round 2 has at least one semi-processed part (G); {boxes!r} "
                         "has none")
    if not _meets_needs(round_no, slots, set(boxes)):
        missing = " or ".join(t.name.lower() for t in ROUND_NEEDS[round_no] if t not in types)
        raise RoundError(f"boxes: round {round_no} has a part of each type, R, G and B (\"in "
                         f"the third round all three types of boxes are introduced\", thesis "
                         f"§3.3.3); {boxes!r} has no {missing} part")
    return types


@dataclass(frozen=True)
class RoundResult(RunResult):
    """One round, as a competition jury would score it, plus what the simulation measured."""

    round: int
    boxes: str
    agvs: int
    rules: str
    seed: int
    start: str
    score: int
    max_score: int
    delivered: int
    placements: tuple[dict, ...]
    finished: bool
    time_s: float
    collisions: int
    deadlocks: int
    distance_m: tuple[float, ...]
    part_errors: tuple[str, ...]


def score(placements, rules: str) -> int:
    """2019: processed parts in the outgoing warehouse. 2022: every correct placement."""
    if rules == "2019":
        return sum(1 for p in placements if p["correct"] and p["kind_of_place"] == "outgoing")
    return sum(1 for p in placements if p["correct"])


def max_score(types, rules: str) -> int:
    return len(types) if rules == "2019" else sum(PLACEMENTS_TO_FINISH[t] for t in types)


def run_round(round: int = 1, boxes: str | None = None, agvs: int = 1, start: str = "sw",
              rules: str = "2019", seed: int = 0, layout: LayoutConfig | str | None = None,
              robot: AgvConfig | str | None = None, dispatch: str = "nearest",
              traffic: str = "windows", delay: DelayConfig | None = None,
              limit_s: float = SLOT_S, floor: Floor | None = None,
              routes: str = "router") -> RoundResult:
    """Run one competition round and score it. Arguments mirror `factory-sim round`.

    Without `robot` the AGVs are the layout's own (its `robot:`), else the kit AGV.
    `routes="tables"` drives the AGVs along the firmware's route tables
    (`routes.table_router`) instead of the router's own search.
    """
    if rules not in RULES:
        raise RoundError(f"rules: {rules!r} is not a rule set (use 2019 or 2022)")
    if isinstance(agvs, bool) or not isinstance(agvs, int) or agvs < 1:
        raise RoundError(f"agvs: need at least one AGV, got {agvs}")
    if floor is None:
        if not isinstance(layout, LayoutConfig):
            layout, source = load_layout(layout)
        else:
            source = "<layout>"
        floor = Floor(layout, source)
    agv_cfg = robot if isinstance(robot, AgvConfig) else agv_for_layout(floor.layout,
                                                                          floor.source, robot)
    if start not in floor.starts:
        raise RoundError(f"start: {start!r} is not a start area of this layout "
                         f"(use {' or '.join(floor.starts)})")
    incoming = floor.places_of_kind("incoming")
    rng = SeededGenerator(seed)
    types = draw_boxes(round, boxes, len(incoming), rng)
    if routes not in ROUTE_SOURCES:
        raise RoundError(f"routes: {routes!r} is not a route source (use router or tables)")
    router = None
    if routes == "tables":
        try:
            router = table_router_for(floor, agv_cfg, start)
        except ValueError as err:   # a floor or robot the table format cannot express
            raise RoundError(f"routes: the route tables cannot drive this floor: {err}") from None
    run = FloorModel(floor, agvs, agv_cfg, start, rng=rng, part_types=ROUND_TYPES[round],
                     delay=delay, dispatch=dispatch, traffic=traffic, router=router)
    for place, ptype in zip(incoming, types, strict=True):
        run.plant.add_part(ptype, place.name)
    done = run.plant.when_delivered(len(types))
    run.run_until(done, limit_s)
    log = sorted(run.log, key=itemgetter(0))
    scores = score_plant(run.plant, types, rules, limit_s)
    return RoundResult(
        round=round, agvs=agvs, rules=rules, seed=seed, start=start, **scores,
        collisions=body_overlaps(log, floor, agv_cfg, run.env.now),
        deadlocks=run.deadlocks(),
        distance_m=tuple(a.distance_m for a in run.agvs),
        part_errors=tuple(part_violations(log)), event_log=EventLog(log))


def draw_boxes(round_no: int, boxes: str | None, slots: int, rng) -> tuple[PartType, ...]:
    """The round's parts: `boxes` checked against the rules, or, when None, an arrangement
    drawn from `rng` among those the round allows."""
    if boxes is None:
        boxes = _drawn_arrangement(round_no, slots, rng) if round_no in ROUND_TYPES else ""
    return check_boxes(round_no, boxes, slots)


def _drawn_arrangement(round_no: int, slots: int, rng) -> str:
    """The arrangement at a uniformly drawn index of `arrangements(round_no, slots)`, found
    without listing them (a 16-slot floor has 3^16): the index is read off, slot by slot, from
    how many allowed arrangements begin with each letter (`_completions`)."""
    letters = "".join(t.letter for t in ROUND_TYPES[round_no])
    completions = _completions(round_no, slots, letters)
    count = completions[slots][frozenset()]
    if count > np.iinfo(np.int64).max:   # beyond one draw's range: a digit per slot, redrawn
        while True:                      # until it holds what the round needs (almost always)
            drawn = "".join(letters[int(d)] for d in rng.integers(len(letters), size=slots))
            if _meets_needs(round_no, slots, set(drawn)):
                return drawn
    index, held, out = int(rng.integers(count)), frozenset(), []
    for left in range(slots - 1, -1, -1):
        for letter in letters:
            after = completions[left][held | {letter}]
            if index < after:
                out.append(letter)
                held |= {letter}
                break
            index -= after
    return "".join(out)


def _completions(round_no: int, slots: int, letters: str) -> list[dict[frozenset, int]]:
    """`table[k][held]`: how many ways k more slots can be filled so that the arrangement,
    already holding the letters `held`, meets its round's needs."""
    sets = [frozenset(c for c, bit in zip(letters, bits, strict=True) if bit)
            for bits in itertools.product((0, 1), repeat=len(letters))]
    table = [{held: int(_meets_needs(round_no, slots, set(held))) for held in sets}]
    for _ in range(slots):
        last = table[-1]
        table.append({held: sum(last[held | {c}] for c in letters) for held in sets})
    return table


def score_plant(plant, types: tuple[PartType, ...], rules: str, limit_s: float) -> dict:
    """A round's outcome as the competition scores it, from where its plant put the parts:
    the fields of `RoundResult` that say what was placed, when and for how many points."""
    kind_of = plant.layout.kind_of
    placements = tuple({"part": part, "type": ptype, "place": place,
                        "kind_of_place": kind_of[place], "t": round_time(t), "correct": correct}
                       for t, _, _, part, place, ptype, correct in plant.placements)
    finished = plant.in_outgoing == len(types)
    last = max((p["t"] for p in placements), default=0.0)
    return {"boxes": boxes_text(types), "score": score(placements, rules),
            "max_score": max_score(types, rules),
            "delivered": sum(1 for p in placements
                             if p["correct"] and p["kind_of_place"] == "outgoing"),
            "placements": placements, "finished": finished,
            "time_s": round_time(last if finished else limit_s)}


def round_time(t: float) -> float:
    return float(f"{t:.3f}")
