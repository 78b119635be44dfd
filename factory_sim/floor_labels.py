"""Names a reader of a floor picture needs: the machines and the warehouses, one label per area.

A floor's places say what they are but not which wall belongs to which machine, so an area is
found from its places: the places of one machine type (or of one warehouse kind) that lie close
together form one area, grown by the walls that touch it, and its label goes just outside that
box: above a machine, on the outer side of a warehouse. On the Robot@Factory Lite field this gives
"machine A", "machine B", "incoming warehouse" and "outgoing warehouse"; on a factory floor with
machines far apart, one label per machine with its name ("A1", ...). A warehouse is one area
however its slots are spread. The plots and the browser page
draw the same labels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from factory_sim.floor import Floor

#: places closer than this many times the area's own spacing belong to one area
JOIN_SPACINGS = 2.0
WAREHOUSES = {"incoming": "incoming warehouse", "outgoing": "outgoing warehouse"}


@dataclass(frozen=True)
class AreaLabel:
    """A label's text and anchor: the middle of its area's top edge (`above`) or bottom edge."""

    text: str
    x: float
    y: float
    above: bool

    def to_dict(self) -> dict:
        return {"text": self.text, "at": [round(self.x, 4), round(self.y, 4)],
                "above": self.above}


Box = tuple[float, float, float, float]


def area_labels(floor: Floor) -> list[AreaLabel]:
    """One label per machine area and per warehouse area of `floor`."""
    areas: list[tuple[str, list[tuple[float, float]], bool]] = []
    types = sorted({m.type for m in floor.machines})
    for kind in types:
        machines = [m for m in floor.machines if m.type == kind]
        spots = {m.name: [floor.places[m.input].part_at, floor.places[m.output].part_at]
                 for m in machines}
        groups = _groups(list(spots.values()))
        for group in groups:
            names = [name for name, pts in spots.items() if pts in group]
            text = f"machine {kind}" if len(groups) == 1 else ", ".join(names)
            areas.append((text, [p for pts in group for p in pts], False))
    for kind, text in WAREHOUSES.items():
        places = [p.part_at for p in floor.places_of_kind(kind)]
        if places:
            areas.append((text, places, True))
    ys = [p[1] for p in floor.pos.values()]
    middle = (min(ys) + max(ys)) / 2
    labels = []
    for text, points, outward in areas:
        x0, y0, x1, y1 = _with_walls(floor, _box(points), _spacing(points))
        above = not outward or (y0 + y1) / 2 >= middle
        labels.append(AreaLabel(text, (x0 + x1) / 2, y1 if above else y0, above))
    return labels


def _box(points) -> Box:
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    return min(xs), min(ys), max(xs), max(ys)


def _spacing(points) -> float:
    """The smallest distance between two of `points` (0 for a lone point)."""
    return min((math.dist(a, b) for i, a in enumerate(points) for b in points[i + 1:]),
               default=0.0)


def _gap(a: Box, b: Box) -> float:
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return math.hypot(dx, dy)


def _groups(items: list[list[tuple[float, float]]]) -> list[list[list[tuple[float, float]]]]:
    """`items` (each a few points) joined into groups whose boxes lie within JOIN_SPACINGS
    times the items' own size of each other (single linkage); items of a single point are
    measured by the spacing of their neighbours instead."""
    if not items:
        return []
    inner = [_spacing(pts) for pts in items if len(pts) > 1]
    centres = [_box(pts) for pts in items]
    between = min((_gap(a, b) for i, a in enumerate(centres) for b in centres[i + 1:]),
                  default=0.0)
    reach = JOIN_SPACINGS * (min(inner) if inner else between)
    groups: list[list[int]] = []
    for i, box in enumerate(centres):
        near = [g for g in groups if any(_gap(box, centres[j]) <= reach for j in g)]
        merged = [i] + [j for g in near for j in g]
        groups = [g for g in groups if g not in near] + [sorted(merged)]
    return [[items[j] for j in g] for g in sorted(groups)]


def _with_walls(floor: Floor, box: Box, reach: float) -> Box:
    """`box` grown to cover every wall that comes within `reach` of it (the area's body)."""
    x0, y0, x1, y1 = box
    for wall in floor.layout.walls:
        wb = (*wall.min, *wall.max)
        if _gap(wb, box) <= reach:
            x0, y0 = min(x0, wb[0]), min(y0, wb[1])
            x1, y1 = max(x1, wb[2]), max(y1, wb[3])
    return x0, y0, x1, y1
