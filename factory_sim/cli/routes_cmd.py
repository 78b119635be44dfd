"""`factory-sim export-routes`: the kit AGV's route tables for its firmware."""

from __future__ import annotations

import sys

from factory_sim.config.shipped import load_agv, load_layout
from factory_sim.floor import Floor
from factory_sim.routes import FORMATS, build_tables, check_tables, export

from .common import UsageError, any_case, output, write_atomic


def add_parsers(sub) -> None:
    """The `export-routes` sub-command."""
    e = sub.add_parser("export-routes", help="route tables for the AGV firmware",
                       description="Export every move of a round as the kit AGV's actions "
                       "(follow, turn, approach, magnet, back off, read), derived from the "
                       "floor graph and the router.")
    e.add_argument("--format", default="c", choices=FORMATS,
                   help="c: a header with the tables in flash (default); json; csv")
    e.add_argument("--start", default="sw", help="start area: sw or ne (default sw)")
    e.add_argument("-o", "--output", metavar="FILE", help="write here instead of stdout")
    e.add_argument("--layout", help="layout YAML (default: the shipped field)")
    e.add_argument("--robot", help="AGV YAML (default: the kit AGV)")
    e.set_defaults(run=cmd_export_routes)


def cmd_export_routes(args) -> int:
    path = output(args.output, None, "-o")
    layout, source = load_layout(args.layout)
    floor = Floor(layout, source)
    args.start = any_case(args.start, floor.starts)
    if args.start not in floor.starts:
        raise UsageError(f"--start: {args.start!r} is not a start area of this layout "
                         f"(use {' or '.join(floor.starts)})")
    try:
        tables = build_tables(floor, load_agv(args.robot), args.start)
        check_tables(tables, floor)
        text = export(tables, args.format)
    except ValueError as err:   # a floor or robot the table format cannot express
        raise UsageError(f"export-routes: {err}") from None
    if path is None:
        sys.stdout.write(text)
        return 0
    try:
        write_atomic(path, text)
    except OSError as err:
        raise UsageError(f"-o: cannot write {str(path)!r}: {err.strerror or err}") from None
    actions = sum(len(r.actions) for r in tables.routes)   # one byte each in the C tables
    print(f"wrote {path}: {len(tables.routes)} routes from start {args.start}, {actions} "
          f"actions, {len(text.encode()):,} bytes ({args.format})")
    return 0
