"""The solution log that LaCAM's tools (its visualiser, its evaluation scripts) read.

`key=value` lines, then `solution=` and one line per timestep, ``t:(x,y),(x,y),...,`` with one
pair per agent in scenario order. Writing it here lets a plan be watched and scored with the
field's own tools; reading it back lets a log from any solver be checked by the validator.
"""

from __future__ import annotations

import re

from .movingai import MapfError

_PAIR = re.compile(r"\((-?\d+),(-?\d+)\)")


def format_log(header: dict[str, object], timesteps: list[list[tuple[int, int]]]) -> str:
    """The log's text: the header's `key=value` lines in order, then the solution."""
    lines = [f"{key}={value}" for key, value in header.items()]
    lines.append("solution=")
    lines += [f"{t}:" + "".join(f"({x},{y})," for x, y in row)
              for t, row in enumerate(timesteps)]
    return "\n".join(lines) + "\n"


def parse_log(text: str, file: str = "<log>") -> tuple[dict[str, str],
                                                         list[list[tuple[int, int]]]]:
    """The header's values (as text) and the solution's timesteps of a log."""
    header: dict[str, str] = {}
    lines = text.splitlines()
    number = 0
    for number, line in enumerate(lines, start=1):
        key, eq, value = line.partition("=")
        if not eq:
            raise MapfError(f"expected 'key=value', got {line[:40]!r}", file=file, line=number)
        if key == "solution":
            break
        header[key] = value
    else:
        raise MapfError("no 'solution=' line", file=file, line=number or None)
    timesteps = []
    for k, line in enumerate(lines[number:], start=number + 1):
        t, colon, pairs = line.partition(":")
        if not colon or t != str(len(timesteps)):
            raise MapfError(f"expected timestep {len(timesteps)} as 'T:(x,y),...', got "
                            f"{line[:40]!r}", file=file, line=k)
        if _PAIR.sub("", pairs).strip(",") or ",," in pairs:
            raise MapfError("a timestep's positions must be written (x,y),(x,y),...", file=file,
                            line=k)
        timesteps.append([(int(x), int(y)) for x, y in _PAIR.findall(pairs)])
    return header, timesteps
