"""What every sub-command shares: one-line usage errors, argument parsers and atomic writes."""

from __future__ import annotations

import argparse
from pathlib import Path

from factory_sim.config import ConfigError
from factory_sim.config.build import bound_problem
from factory_sim.config.layout import COORD
from factory_sim.config.scenario import grid_problem
from factory_sim.errors import FactorySimError
from factory_sim.files import write_atomic
from factory_sim.limits import MAX_AGVS, MAX_CONTROL_STEPS, MAX_HOURS, MAX_SEED

__all__ = ["MAX_AGVS", "MAX_HOURS", "write_atomic"]   # shared with the commands from here


class UsageError(FactorySimError, ValueError):
    """A command line that cannot be run."""


class Parser(argparse.ArgumentParser):
    def error(self, message: str):   # one line, not usage + message
        raise UsageError(message)




def parse_xy(text: str, option: str) -> tuple[float, float]:
    """'5,5' -> (5.0, 5.0); a UsageError names the option otherwise."""
    try:
        x, y = (_read_number(v) for v in text.split(","))
    except ValueError:
        raise UsageError(f"{option}: {text!r} is not a point (write X,Y in metres)") from None
    for axis, value in (("x", x), ("y", y)):
        if problem := bound_problem(value, COORD):
            raise UsageError(f"{option}: {axis} {problem}")
    return float(x), float(y)


def number(text: str, meta, option: str) -> float:
    """A number given on the command line, within the bounds a config field declares in its
    metadata (`meta`)."""
    try:
        value = _read_number(text)
    except ValueError:
        raise UsageError(f"{option}: {text!r} is not a number") from None
    if problem := bound_problem(value, meta):
        raise UsageError(f"{option}: {problem}")
    return float(value)


def _read_number(text: str) -> int | float:
    """An integer kept exact, so that 400 digits are out of bounds rather than infinity."""
    try:
        return int(text)
    except ValueError:
        return float(text)


def check_map_budget(scenario, source: str, radius_m: float, robot: str) -> None:
    """Refuse a map whose grids, dilated by the radius of the robot (read from file `robot`),
    are over their limits, before any grid is allocated; a scenario's own radius is checked
    when the scenario is read."""
    if scenario.robot_radius_m is None and (problem := grid_problem(
            scenario.bounds_min, scenario.bounds_max, scenario.resolution_m, radius_m)):
        raise UsageError(f"{source} with the robot of {robot}: {problem}")


def check_steps(duration_s: float, period_s: float, option: str) -> None:
    """Refuse a continuous run of more control steps (duration / period) than the budget."""
    steps = duration_s / period_s
    if steps > MAX_CONTROL_STEPS:
        raise UsageError(f"{option}: {duration_s:g} s at the robot's period_s {period_s:g} s is "
                         f"{steps:,.0f} control steps, more than MAX_CONTROL_STEPS = "
                         f"{MAX_CONTROL_STEPS:,}")


def any_case(text: str, names) -> str:
    """The name among `names` that `text` writes in any case (`NE` for `ne`); `text` itself if
    none, for the option's own check to refuse."""
    return next((n for n in names if n.lower() == text.lower()), text)


def count(n: int, noun: str) -> str:
    """'1 AGV', '3 AGVs': a number and its noun, in the plural unless it is one."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def seed(text: str) -> int:
    """A run's seed: a non-negative 64-bit integer."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if problem := bound_problem(value, {"min": 0, "max": MAX_SEED}):
        raise argparse.ArgumentTypeError(f"{problem} (MAX_SEED)")
    return value


def bounded_int(low: int, high: int):
    """An argparse type for an integer in [low, high]."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if problem := bound_problem(value, {"min": low, "max": high}):
            raise argparse.ArgumentTypeError(problem)
        return value
    return parse


#: a shift's length: at most a week
HOURS = {"gt": 0.0, "max": MAX_HOURS, "unit": "h"}


def hours(text: str) -> float:
    """A shift length in hours: finite, > 0 and at most a week."""
    try:
        value = _read_number(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if problem := bound_problem(value, HOURS):
        raise argparse.ArgumentTypeError(problem)
    return float(value)


def output(path: str | None, suffix: str | None, option: str) -> Path | None:
    """An output file the user named, checked before any work is done."""
    if path is None:
        return None
    p = Path(path)
    if suffix is not None and p.suffix.lower() != suffix:
        raise UsageError(f"{option}: {path!r} must end in {suffix}")
    if p.is_dir():
        raise UsageError(f"{option}: {path!r} is a directory")
    if not p.parent.is_dir():
        raise UsageError(f"{option}: the folder of {path!r} does not exist")
    return p


def add_common_options(parser, plot_help: str) -> None:
    """The options every run command takes: its seed, JSON output and a picture."""
    parser.add_argument("--seed", type=seed, default=0,
                        help="seed of the run's random numbers (default 0)")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    parser.add_argument("--plot", metavar="FILE.png", help=plot_help)


def in_cli_terms(err: Exception, parser: argparse.ArgumentParser, args) -> str:
    """A library error as the command line says it: the library names a parameter (`boxes:`),
    the command its option (`--boxes:`). The first or, after a file's name, the second part of
    the message is renamed when the command has an option of that name. A ConfigError's parts
    name a file's fields, not options, and are left as they are."""
    message = str(err)
    if args is None or isinstance(err, ConfigError):
        return message
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    flags = {a.dest: max(a.option_strings, key=len)
             for a in commands.choices[args.command]._actions if a.option_strings}
    parts = message.split(": ")
    for i, part in enumerate(parts[:2]):
        if part in flags:
            parts[i] = flags[part]
            return ": ".join(parts)
    return message
