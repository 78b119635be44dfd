"""The messages a browser may send the control application, and their validation.

Every message is one JSON object with a `type` and that type's fields, nothing else. Anything
else (not JSON, too large, an unknown type or field, a wrong kind of value, a number that is not
finite or out of range) is refused with a `ProtocolError` whose text the server sends back, so a
broken or hostile client costs an error reply and nothing more.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

from factory_sim.errors import FactorySimError

#: the version of the message format; `hello` announces it, a client may state it as `v`
VERSION = 1
#: the largest message accepted, in bytes (the longest legitimate one is under 200)
MAX_BYTES = 4096
#: the real-time factors the operator may choose
SPEED_RANGE = (0.1, 20.0)
#: coordinates beyond this are nonsense on any floor (metres)
MAX_COORD_M = 1e4


class ProtocolError(FactorySimError, ValueError):
    """A message the server refuses; the text says why."""


@dataclass(frozen=True)
class Field:
    """One field of a message: its kind ("number", "int", "bool", "str"), bounds, default."""

    kind: str
    low: float = -math.inf
    high: float = math.inf
    required: bool = True
    default: object = None
    max_len: int = 16


def _xy(required: bool = True) -> dict[str, Field]:
    return {k: Field("number", -MAX_COORD_M, MAX_COORD_M, required) for k in ("x", "y")}


MESSAGES: dict[str, dict[str, Field]] = {
    "add_waypoint": _xy(),
    "remove_waypoint": _xy(),
    "reset": {},
    "start": {"loop": Field("bool", required=False, default=True)},
    "stop": {},
    "pause": {"paused": Field("bool")},
    "speed": {"factor": Field("number", *SPEED_RANGE)},
    "leak": _xy(required=False),
    "teleop": {"on": Field("bool")},
    "drive": {"forward": Field("number", -1.0, 1.0), "turn": Field("number", -1.0, 1.0)},
    "field": {},
    "restart": {},
    "competition": {"round": Field("int", 1, 3), "boxes": Field("str", max_len=8),
                    "agvs": Field("int", 1, 4, required=False, default=1),
                    "rules": Field("str", required=False, default="2019"),
                    "start": Field("str", required=False, default="sw")},
}


def parse(data: str | bytes) -> dict:
    """The message as a dict with its defaults filled in, or a ProtocolError."""
    if len(data) > MAX_BYTES:
        raise ProtocolError(f"message too large ({len(data)} bytes; at most {MAX_BYTES})")
    try:
        msg = json.loads(data, parse_constant=_no_constant)
    except (ValueError, RecursionError):
        raise ProtocolError("not a JSON message") from None
    if not isinstance(msg, dict):
        raise ProtocolError("a message is a JSON object")
    kind = msg.pop("type", None)
    if not isinstance(kind, str) or kind not in MESSAGES:
        raise ProtocolError(f"unknown message type {kind!r}; known: {', '.join(MESSAGES)}")
    version = msg.pop("v", VERSION)
    if version != VERSION or isinstance(version, bool):
        raise ProtocolError(f"{kind}: version {version!r} is not {VERSION}")
    fields = MESSAGES[kind]
    extra = sorted(set(msg) - set(fields))
    if extra:
        raise ProtocolError(f"{kind}: unknown field {extra[0]!r}")
    out = {"type": kind}
    for name, spec in fields.items():
        if name in msg:
            out[name] = _value(kind, name, spec, msg[name])
        elif spec.required:
            raise ProtocolError(f"{kind}: missing field {name!r}")
        else:
            out[name] = spec.default
    if kind == "leak" and (out["x"] is None) != (out["y"] is None):
        raise ProtocolError("leak: give both x and y, or neither")
    return out


def _value(kind: str, name: str, spec: Field, value):
    where = f"{kind}.{name}"
    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise ProtocolError(f"{where}: must be true or false")
        return value
    if spec.kind == "str":
        if not isinstance(value, str) or len(value) > spec.max_len:
            raise ProtocolError(f"{where}: must be a string of at most {spec.max_len} characters")
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ProtocolError(f"{where}: must be a number")
    if spec.kind == "int" and not isinstance(value, int):
        raise ProtocolError(f"{where}: must be a whole number")
    # compared before any conversion: a 400-digit integer is beyond every bound, not a float
    if not (spec.low <= value <= spec.high) or (isinstance(value, float)
                                                 and not math.isfinite(value)):
        raise ProtocolError(f"{where}: {_shown(value)} is outside "
                            f"[{spec.low:g}, {spec.high:g}]")
    return value if spec.kind == "int" else float(value)


def _shown(value: int | float) -> str:
    """A number as the error reply quotes it: a huge integer by its size, not its digits."""
    text = repr(value)
    return text if len(text) <= 24 else f"an integer of {len(text.lstrip('-'))} digits"


def _no_constant(name: str):
    """JSON has no NaN or Infinity; Python's reader would accept them."""
    raise ValueError(name)
