"""Route tables for the kit AGV's firmware: built from the floor graph and the router, checked
by walking them back over the graph, exported as a C header, JSON or CSV."""

from .actions import Action, Op
from .export import FORMATS, export
from .tables import RouteEntry, RouteTables, build_tables
from .walker import WalkError, check_tables, walk

__all__ = ["FORMATS", "Action", "Op", "RouteEntry", "RouteTables", "WalkError", "build_tables",
           "check_tables", "export", "walk"]
