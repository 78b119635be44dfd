"""Building frozen dataclasses from loaded configuration trees.

The dataclass is the schema: field annotations give the types, defaults make fields optional,
and field metadata adds bounds (``min``, ``gt``, ``max``, with their ``unit`` and, optionally,
``why``) and sequence lengths (``len``, or ``max_len``: the name of a `factory_sim.limits`
constant). Bounds apply to every number of a field, so a `Point` field bounds both coordinates.
A float must be finite whatever its bounds, and a sequence is measured before its items are
converted, so a value never reaches the code below as NaN, infinity or an allocation nobody
budgeted. Every problem becomes a one-line `ConfigError` naming the file, the line and the
dotted field path, so a wrong value in a layout file is found without reading a traceback.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import operator
import os
import types
from collections.abc import Mapping
from typing import Any, Literal, TypeVar, Union, get_args, get_origin, get_type_hints

from factory_sim import limits

from .yamlsafe import ConfigError, describe, load_yaml

T = TypeVar("T")

_SCALARS = {int: "an integer", float: "a number", str: "a string", bool: "a boolean"}
_BOUNDS = (("min", operator.ge, ">="), ("gt", operator.gt, ">"), ("max", operator.le, "<="))


def build(cls: type[T], tree: Mapping[str, Any], *, where: str = "") -> T:
    """Build the frozen dataclass `cls` from `tree`, checking types, bounds and `validate()`.

    `tree` is what `load_yaml` returns, or a plain dict when a configuration is made in code;
    errors then say ``<dict>`` instead of FILE:LINE. `where` is the dotted path of `tree` within
    a larger configuration, used as the prefix of field paths in messages.
    """
    return _dataclass(cls, tree, where, getattr(tree, "file", None), getattr(tree, "line", None))


def load_config(cls: type[T], path: str | os.PathLike[str]) -> T:
    """Read the YAML file at `path` and build `cls` from it."""
    return build(cls, load_yaml(path))


def build_field(cls: type, name: str, value: Any, *, path: str, file: str | None,
                line: int | None) -> Any:
    """Convert and check one value for field `name` of dataclass `cls`, as `build` would.

    For configurations whose values come from several places (a study's fixed values, grid
    lists and samples), so each value is checked where it was written.
    """
    f = {f.name: f for f in dataclasses.fields(cls)}[name]
    converted = _convert(get_type_hints(cls)[name], value, path, file, line, f.metadata)
    _check_metadata(converted, f.metadata, path, file, line)
    return converted


def metadata_of(cls: type, name: str) -> Mapping[str, Any]:
    """The bounds and unit declared for field `name` of dataclass `cls`, for checking a value
    given elsewhere (a command-line option) against the same declaration."""
    return {f.name: f for f in dataclasses.fields(cls)}[name].metadata


def bound_problem(value: int | float, meta: Mapping[str, Any]) -> str | None:
    """What is wrong with a number against the bounds of a field's metadata, or None.

    Python compares an int of any size with a float exactly, so a 400-digit integer is out of
    bounds here rather than an overflow later; NaN and infinity are never within bounds.
    """
    unit = meta.get("unit", "")
    shown = _show(value, unit)
    if isinstance(value, float) and not math.isfinite(value):
        return f"must be a finite number, got {shown}"
    for key, holds, text in _BOUNDS:
        if key in meta and not holds(value, meta[key]):
            why = f" ({meta['why']})" if "why" in meta else ""
            return f"must be {text} {_show(meta[key], unit)}{why}, got {shown}"
    return None


def describe_bounds(meta: Mapping[str, Any]) -> str:
    """The bounds of a field's metadata in words (">= 0.001 s, <= 1.0 s"), as `bound_problem`
    states them; "" for a field without bounds. For the generated reference pages."""
    unit = meta.get("unit", "")
    text = ", ".join(f"{sign} {_show(meta[key], unit)}" for key, _, sign in _BOUNDS
                     if key in meta)
    return f"{text} ({meta['why']})" if text and "why" in meta else text


def _show(value: int | float, unit: str) -> str:
    """A number for a message: with its unit, unless it is NaN or infinite; a huge integer by
    its length, so the message stays one readable line."""
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    huge = isinstance(value, int) and abs(value) >= 10**20
    text = f"an integer of {len(str(abs(value)))} digits" if huge else repr(value)
    return f"{text} {unit}" if unit else text


def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def _fail(problem: str, path: str, file: str | None, line: int | None) -> ConfigError:
    return ConfigError(f"{path}: {problem}" if path else problem, file=file, line=line, field=path)


def _line_of(container: Any, key: Any, fallback: int | None) -> int | None:
    """The line of a key or item of a loaded container; plain dicts and lists have none."""
    lines = getattr(container, "lines", None)
    return fallback if lines is None else lines[key]


def _dataclass(cls: type[T], value: Any, path: str, file: str | None, line: int | None) -> T:
    if not isinstance(value, Mapping):
        raise _fail(f"expected a mapping, got {describe(value)}", path, file, line)
    line = getattr(value, "line", line)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    in_path = f" in {path}" if path else ""
    for key in value:
        if key not in fields:
            close = difflib.get_close_matches(str(key), fields, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ConfigError(f"unknown key {key!r}{in_path}{hint}", file=file,
                              line=_line_of(value, key, line), field=_join(path, str(key)))
    hints = get_type_hints(cls)
    kwargs = {}
    for name, f in fields.items():
        if name in value:
            at = _line_of(value, name, line)
            kwargs[name] = _convert(hints[name], value[name], _join(path, name), file, at,
                                    f.metadata)
            _check_metadata(kwargs[name], f.metadata, _join(path, name), file, at)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ConfigError(f"missing required key {name!r}{in_path}", file=file, line=line,
                              field=_join(path, name))
    try:
        obj = cls(**kwargs)
        validate = getattr(cls, "validate", None)
        if validate is not None:
            validate(obj)
    except ValueError as err:
        # A message that starts with one of the mapping's keys points at that key's line.
        first = str(err).split(" ", 1)[0].split(":", 1)[0].split("[", 1)[0].split(".", 1)[0]
        at = _line_of(value, first, line) if first in value else line
        raise _fail(str(err), path, file, at) from None
    return obj


def _check_metadata(value: Any, meta: Mapping[str, Any], path: str, file: str | None,
                    line: int | None) -> None:
    if value is None:
        return
    if "len" in meta and len(value) != meta["len"]:
        raise _fail(f"must have {meta['len']} items, got {len(value)}", path, file, line)


def _convert(tp: Any, value: Any, path: str, file: str | None, line: int | None,
             meta: Mapping[str, Any] | None = None) -> Any:
    """Convert `value` to the annotation `tp`, checking each number against the bounds in
    `meta`; unsupported annotations are programming errors."""
    meta = meta or {}
    origin, args = get_origin(tp), get_args(tp)
    if origin in (Union, types.UnionType):
        rest = [arg for arg in args if arg is not type(None)]
        if len(rest) != 1 or len(args) != 2:
            raise TypeError(f"unsupported annotation {tp!r}: only 'T | None' unions are supported")
        return None if value is None else _convert(rest[0], value, path, file, line, meta)
    if origin is Literal:
        if any(value == arg and type(value) is type(arg) for arg in args):
            return value
        if type(value) is int and str(value) in args:   # an unquoted year: `rules: 2019`
            return str(value)
        choices = ", ".join(repr(arg) for arg in args)
        raise _fail(f"{value!r} is not one of {choices}", path, file, line)
    if dataclasses.is_dataclass(tp):
        return _dataclass(tp, value, path, file, line)
    if origin is tuple:
        return _tuple(args, value, path, file, line, meta)
    if origin is dict:
        return _dict(args, value, path, file, line, meta)
    if tp in _SCALARS:
        return _scalar(tp, value, path, file, line, meta)
    raise TypeError(f"unsupported annotation {tp!r} for config field {path!r}")


def _tuple(args: tuple[Any, ...], value: Any, path: str, file: str | None,
           line: int | None, meta: Mapping[str, Any]) -> tuple[Any, ...]:
    if not isinstance(value, (list, tuple)):
        raise _fail(f"expected a list, got {describe(value)}", path, file, line)
    if len(args) == 2 and args[1] is Ellipsis:
        if "max_len" in meta:
            limit = getattr(limits, meta["max_len"])
            if len(value) > limit:
                raise _fail(f"{len(value)} items are more than {meta['max_len']} = {limit}",
                            path, file, line)
            meta = {k: v for k, v in meta.items() if k != "max_len"}
        item_types = (args[0],) * len(value)
    elif len(value) != len(args):
        raise _fail(f"expected {len(args)} items, got {len(value)}", path, file, line)
    else:
        item_types = args
    return tuple(
        _convert(tp, item, f"{path}[{i}]", file, _line_of(value, i, line), meta)
        for i, (tp, item) in enumerate(zip(item_types, value, strict=True))
    )


def _dict(args: tuple[Any, ...], value: Any, path: str, file: str | None,
          line: int | None, meta: Mapping[str, Any]) -> dict[str, Any]:
    if args[0] is not str:
        raise TypeError(f"config field {path!r}: dict keys must be annotated as str")
    if not isinstance(value, Mapping):
        raise _fail(f"expected a mapping, got {describe(value)}", path, file, line)
    result = {}
    for key, item in value.items():
        at = _line_of(value, key, line)
        if not isinstance(key, str):
            raise _fail(f"keys must be strings, got {describe(key)} {key!r}", path, file, at)
        result[key] = _convert(args[1], item, _join(path, key), file, at, meta)
    return result


def _scalar(tp: type, value: Any, path: str, file: str | None, line: int | None,
            meta: Mapping[str, Any]) -> Any:
    # bool is an int subclass, so it is refused explicitly wherever a number is expected.
    accepted = (int, float) if tp is float else tp
    if isinstance(value, bool) != (tp is bool) or not isinstance(value, accepted):
        hint = ""
        if tp in (int, float) and isinstance(value, str) and _looks_numeric(value):
            hint = f" {value!r} (YAML reads exponents only with a dot, e.g. 1.0e-9)"
        raise _fail(f"expected {_SCALARS[tp]}, got {describe(value)}{hint}", path, file, line)
    if tp is float and isinstance(value, int) and abs(value) < 10**300:
        value = float(value)
    if tp in (int, float) and (problem := bound_problem(value, meta)):
        raise _fail(problem, path, file, line)
    if tp is not float:
        return value
    try:
        return float(value)
    except OverflowError:
        raise _fail(f"{value} is too large for a number", path, file, line) from None


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
