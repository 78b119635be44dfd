"""Reading the MovingAI MAPF benchmark formats: grid maps (`.map`) and scenarios (`.scen`).

The field's instances are published in these two formats, so reading them is what lets a
solver here be compared with the published ones on the same instances. Every problem is a
one-line `MapfError` naming the file and line; nothing past the reader sees a malformed file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from factory_sim.config.yamlsafe import ConfigError, read_text
from factory_sim.limits import MAX_MAPF_CELLS, MAX_MAPF_FILE_BYTES

FREE = frozenset(".GS")
BLOCKED = frozenset("@OTW")


class MapfError(ConfigError):
    """A MAPF map, scenario or instance that cannot be solved as given: ``FILE:LINE: what``."""


@dataclass(frozen=True)
class GridMap:
    """A grid map: `free[y, x]` is True where an agent may stand (x = column, y = row)."""

    file: str
    free: np.ndarray

    @property
    def height(self) -> int:
        return self.free.shape[0]

    @property
    def width(self) -> int:
        return self.free.shape[1]


@dataclass(frozen=True)
class ScenarioEntry:
    """One agent of a scenario: its start and goal as (x, y), and the line it came from."""

    line: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def _lines(file: str) -> list[str]:
    return read_text(file, MAX_MAPF_FILE_BYTES, "MAX_MAPF_FILE_BYTES", MapfError).splitlines()


def _header(lines: list[str], index: int, key: str, file: str) -> str:
    """The value of header line `index`, which must read `key VALUE`."""
    if index >= len(lines):
        raise MapfError(f"the file ends before its '{key}' line", file=file, line=index + 1)
    words = lines[index].split()
    if len(words) != 2 or words[0].lower() != key:
        raise MapfError(f"expected '{key} VALUE', got {lines[index][:60]!r}", file=file,
                        line=index + 1)
    return words[1]


def _size(text: str, key: str, file: str, line: int) -> int:
    if not text.isdigit() or not 1 <= int(text) <= MAX_MAPF_CELLS:
        raise MapfError(f"{key}: {text[:20]!r} is not a whole number of cells from 1 to "
                        f"{MAX_MAPF_CELLS:,}", file=file, line=line)
    return int(text)


def read_map(file: str) -> GridMap:
    """A `.map` file: `type octile`, `height H`, `width W`, `map`, then H rows of W cells."""
    lines = _lines(file)
    kind = _header(lines, 0, "type", file)
    if kind.lower() != "octile":
        raise MapfError(f"type: {kind[:20]!r} is not a grid map type (expected 'octile')",
                        file=file, line=1)
    height = _size(_header(lines, 1, "height", file), "height", file, 2)
    width = _size(_header(lines, 2, "width", file), "width", file, 3)
    if height * width > MAX_MAPF_CELLS:
        raise MapfError(f"{width} x {height} is {height * width:,} cells, more than "
                        f"MAX_MAPF_CELLS = {MAX_MAPF_CELLS:,}", file=file, line=3)
    if len(lines) < 4 or lines[3].strip().lower() != "map":
        raise MapfError("expected the line 'map' after the header", file=file, line=4)
    rows = lines[4:4 + height]
    if len(rows) < height:
        raise MapfError(f"the map has {len(rows)} rows, its header says height {height}",
                        file=file, line=len(lines) + 1)
    free = np.zeros((height, width), dtype=bool)
    for y, row in enumerate(rows):
        line = 5 + y
        cells = row.rstrip()   # trailing blanks are not cells
        if len(cells) != width:
            raise MapfError(f"row {y} has {len(cells)} cells, the header says width {width}",
                            file=file, line=line)
        for x, cell in enumerate(cells):
            if cell not in FREE and cell not in BLOCKED:
                raise MapfError(f"column {x + 1}: {cell!r} is not a cell ('.', 'G', 'S' free; "
                                "'@', 'O', 'T', 'W' blocked)", file=file, line=line)
        free[y] = [cell in FREE for cell in cells]
    for i, extra in enumerate(lines[4 + height:], start=5 + height):
        if extra.strip():
            raise MapfError(f"text after the {height} rows of the map: {extra[:40]!r}",
                            file=file, line=i)
    return GridMap(file, free)


def _field_int(text: str, name: str, file: str, line: int) -> int:
    if not text.isdigit() or len(text) > 9:
        raise MapfError(f"{name}: {text[:20]!r} is not a whole number from 0 to 999,999,999",
                        file=file, line=line)
    return int(text)


def read_scenario(file: str, count: int) -> list[ScenarioEntry]:
    """The first `count` agents of a `.scen` file (`version 1`, then one tab-separated line
    per agent: bucket, map, width, height, start x, start y, goal x, goal y, optimal length)."""
    lines = _lines(file)
    version = _header(lines, 0, "version", file)
    try:
        known = float(version) == 1
    except ValueError:
        known = False
    if not known:
        raise MapfError(f"version: {version[:20]!r} is not a scenario version this reader "
                        "knows (expected 'version 1')", file=file, line=1)
    entries: list[ScenarioEntry] = []
    for number, text in enumerate(lines[1:], start=2):
        if len(entries) == count:
            break
        if not text.strip():
            continue
        fields = text.split("\t")
        if len(fields) != 9:
            fields = text.split()
        if len(fields) != 9:
            raise MapfError(f"expected 9 tab-separated fields (bucket, map, width, height, "
                            f"start x, start y, goal x, goal y, optimal length), got "
                            f"{len(fields)}", file=file, line=number)
        fields = [f.strip() for f in fields]
        _field_int(fields[0], "bucket", file, number)
        w, h, sx, sy, gx, gy = (_field_int(v, name, file, number) for v, name in zip(
            fields[2:8], ("width", "height", "start x", "start y", "goal x", "goal y"),
            strict=True))
        try:
            optimal = float(fields[8])
        except ValueError:
            optimal = math.nan
        if not math.isfinite(optimal) or optimal < 0:
            raise MapfError(f"optimal length: {fields[8][:20]!r} is not a finite number >= 0",
                            file=file, line=number)
        entries.append(ScenarioEntry(number, fields[1], w, h, (sx, sy), (gx, gy), optimal))
    if len(entries) < count:
        raise MapfError(f"the scenario has {len(entries)} agents, fewer than the {count} asked "
                        "for", file=file)
    return entries
