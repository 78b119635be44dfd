"""`factory-sim mapf`: a one-shot MovingAI instance solved, checked and written as LaCAM's log."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from factory_sim.limits import MAX_MAPF_AGENTS, MAX_MAPF_TIME_S
from factory_sim.mapf import SOLVER_NAME, check_solution, format_log, load_instance, solve

from .common import UsageError, bounded_int, number, output, seed, write_atomic
from .progress import add_quiet_option, progress_bar

TIME_LIMIT = {"gt": 0.0, "max": MAX_MAPF_TIME_S, "unit": "s"}


def add_parsers(sub) -> None:
    """The `mapf` sub-command."""
    m = sub.add_parser("mapf", help="solve a MovingAI MAPF instance (LaCAM over PIBT)",
                       description="Plan collision-free paths for the first N agents of a "
                       "MovingAI scenario on its grid map (4-connected, unit moves, waits "
                       "allowed), check them, and write them in the log format LaCAM's tools "
                       "read. Exit 0 solved, 1 not solved in the time limit (or proved "
                       "unsolvable), 2 bad input.")
    m.add_argument("--map", required=True, metavar="FILE.map", help="MovingAI grid map")
    m.add_argument("--scen", required=True, metavar="FILE.scen", help="MovingAI scenario")
    m.add_argument("--agents", required=True, type=bounded_int(1, MAX_MAPF_AGENTS),
                   metavar="N", help="solve for the scenario's first N agents "
                   f"(1 to MAX_MAPF_AGENTS = {MAX_MAPF_AGENTS:,})")
    m.add_argument("--time-limit", default="10", metavar="S",
                   help="planning time limit in seconds, distance tables included (default 10)")
    m.add_argument("--output", metavar="SOLUTION.txt", help="write the solution log here")
    m.add_argument("--json", action="store_true", help="one JSON object on stdout")
    m.add_argument("--seed", type=seed, default=0, help="seed of the tie-breaks (default 0)")
    add_quiet_option(m)
    m.set_defaults(run=cmd_mapf)


def cmd_mapf(args) -> int:
    time_limit = number(args.time_limit, TIME_LIMIT, "--time-limit")
    path = output(args.output, None, "--output")
    instance = load_instance(args.map, args.scen, args.agents)
    plan = solve(instance, time_limit, args.seed,
                 progress=progress_bar(f"mapf: {args.agents} agents, seconds of the limit",
                                       args.quiet))
    starts = [e.start for e in instance.agents]
    goals = [e.goal for e in instance.agents]
    soc = makespan = 0
    if plan.solved:   # the costs as the independent validator counts them
        costs = check_solution(instance.grid.free, starts, goals, plan.timesteps)
        soc, soc_lb, makespan = costs.soc, costs.soc_lb, costs.makespan
    else:
        soc_lb = plan.soc_lb
    result = {"solved": plan.solved, "soc": soc, "soc_lb": soc_lb, "makespan": makespan,
              "comp_time_ms": round(plan.comp_time_ms, 3), "agents": args.agents}
    if path is not None:
        header = {"agents": args.agents, "map_file": Path(args.map).name, "solver": SOLVER_NAME,
                  "solved": int(plan.solved), "soc": soc, "soc_lb": soc_lb,
                  "makespan": makespan, "comp_time": round(plan.comp_time_ms),
                  "seed": args.seed}
        try:
            write_atomic(path, format_log(header, plan.timesteps))
        except OSError as err:
            raise UsageError(f"--output: cannot write {str(path)!r}: "
                             f"{err.strerror or err}") from None
    if args.json:
        print(json.dumps(result))
    elif plan.solved:
        print(f"solved {args.agents} agents in {plan.comp_time_ms:.0f} ms: SOC {soc} "
              f"(lower bound {soc_lb}, x{soc / max(soc_lb, 1):.3f}), makespan {makespan}"
              + (f"; wrote {path}" if path else ""))
    if not plan.solved:
        why = ("no solution exists: the search tried every configuration" if
               plan.proved_unsolvable else f"not solved within the time limit of {time_limit:g} s")
        print(f"factory-sim: mapf: {args.agents} agents: {why}", file=sys.stderr)
        return 1
    return 0
