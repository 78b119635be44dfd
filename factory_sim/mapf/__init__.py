"""MAPF grid floors: the MovingAI formats, a complete one-shot solver (LaCAM over PIBT), an
independent validator and the solution log of the field's tools."""

from .instance import Instance, load_instance
from .log_format import format_log, parse_log
from .movingai import GridMap, MapfError, ScenarioEntry, read_map, read_scenario
from .solver import SOLVER_NAME, Plan, solve
from .validate import InvalidSolution, SolutionCosts, check_solution

__all__ = ["SOLVER_NAME", "GridMap", "Instance", "InvalidSolution", "MapfError", "Plan",
           "ScenarioEntry", "SolutionCosts", "check_solution", "format_log", "load_instance",
           "parse_log", "read_map", "read_scenario", "solve"]
