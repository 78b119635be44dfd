"""A competition round for the browser: the field to draw and the AGVs and parts sampled in time.

The round is `run_round`'s; positions come from its event log through `viz.animate.Replay`, the
same reading of the log the GIF animation uses, sampled every `FRAME_S` so the browser only
interpolates between frames.
"""

from __future__ import annotations

from functools import cache

from factory_sim.competition import ROUND_TYPES, RULES, arrangements, run_round
from factory_sim.config.shipped import load_layout
from factory_sim.floor import Floor
from factory_sim.floor_labels import area_labels
from factory_sim.replay import Replay

FRAME_S = 0.2


@cache
def shipped_floor() -> Floor:
    """The Robot@Factory Lite field, built once per process."""
    layout, source = load_layout()
    return Floor(layout, source)


def choices() -> dict:
    """What the operator may pick: rounds with their arrangements, rule sets, start areas."""
    return {"rounds": {str(r): arrangements(r) for r in ROUND_TYPES}, "rules": list(RULES),
            "starts": list(shipped_floor().starts)}


def field_drawing(floor: Floor) -> dict:
    """The sheet (centred on the origin), printed lines, walls, places, start areas (corners
    and name) and the names of the machines and warehouses (`floor_labels`), in metres."""
    layout = floor.layout
    w, h = layout.sheet_m
    return {"bounds": [[-w / 2, -h / 2], [w / 2, h / 2]], "line_width": layout.line_width_m,
            "lines": [[list(p) for p in line.points] for line in layout.lines],
            "walls": [[*w.min, *w.max] for w in layout.walls],
            "places": [{"name": p.name, "kind": p.kind, "at": list(p.part_at)}
                       for p in floor.places.values()],
            "starts": [[*s.area_min, *s.area_max, s.name] for s in floor.starts.values()],
            "labels": [label.to_dict() for label in area_labels(floor)]}


def round_frames(round_no: int, boxes: str, agvs: int, rules: str, start: str,
                 seed: int) -> dict:
    """Run the round and sample it: each frame is [t, AGV positions, parts (x, y, type)]."""
    floor = shipped_floor()
    result = run_round(round_no, boxes, agvs=agvs, start=start, rules=rules, seed=seed,
                       floor=floor)
    replay = Replay(list(result.event_log), floor)
    ids = sorted(replay.present)
    frames = []
    for k in range(int(max(replay.end_s, result.time_s) / FRAME_S) + 2):
        t = k * FRAME_S
        where = [replay.agv_at(a, t) for a in ids]
        parts = [[round(p[0], 4), round(p[1], 4), letter]
                 for p, letter in replay.parts_at(t).values()]
        frames.append([round(t, 3), [None if p is None else [round(p[0], 4), round(p[1], 4)]
                                     for p in where], parts])
    summary = {k: v for k, v in result.to_dict().items()
               if k in ("round", "boxes", "agvs", "rules", "seed", "start", "score", "max_score",
                        "delivered", "finished", "time_s", "collisions", "deadlocks")}
    return {"field": field_drawing(floor), "agvs": ids, "frame_s": FRAME_S, "frames": frames,
            "result": summary}
