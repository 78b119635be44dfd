"""`factory-sim patrol`: the AMR on its working route, noticing a gas leak and searching for it."""

from __future__ import annotations

import json
from pathlib import Path

from factory_sim.config.scenario import LEAK_TIME, THRESHOLD
from factory_sim.config.shipped import amr_file, load_amr, load_scenario
from factory_sim.missions.navigate import robot_radius_m
from factory_sim.missions.patrol import check_leak, run_patrol
from factory_sim.planning import PLANNERS
from factory_sim.robot.gas import GAS_ARRAYS
from factory_sim.search import DEFAULT_STRATEGY, STRATEGIES

from .common import (
    UsageError,
    add_common_options,
    any_case,
    check_map_budget,
    check_steps,
    count,
    number,
    output,
    parse_xy,
    write_atomic,
)
from .nav_cmds import add_localization_option, localization_text, uwb_of
from .progress import add_quiet_option, progress_bar

DEFAULT_PATROL = "patrol_factory.yaml"
#: the longest patrol: a day of simulated time
MAX_TIME = {"gt": 0.0, "max": 86_400.0, "unit": "s"}


def add_parsers(sub) -> None:
    """The `patrol` sub-command."""
    p = sub.add_parser("patrol", help="patrol a working route and search for a gas leak",
                       description="The AMR drives its working route sampling the gas field; "
                       "when the filtered reading reaches the threshold it leaves the route and "
                       "searches for the source, mapping and planning round obstacles it sees "
                       "with its LIDAR.")
    p.add_argument("--layout", help=f"scenario YAML with a route and a leak "
                   f"(default: {DEFAULT_PATROL})")
    p.add_argument("--robot", help="AMR YAML (default: thesis_amr.yaml)")
    p.add_argument("--leak", metavar="X,Y", help="leak position in metres (default: the "
                   "scenario's)")
    p.add_argument("--leak-time", metavar="T",
                   help="when the leak starts, in seconds (default: the scenario's)")
    p.add_argument("--threshold", metavar="Z",
                   help="detection threshold on the 0-100 scale (default: the scenario's)")
    p.add_argument("--planner", default="wastar", choices=PLANNERS.names())
    p.add_argument("--search", default=DEFAULT_STRATEGY, metavar="NAME|all",
                   help=f"search strategy: {', '.join(STRATEGIES.names())} or all, in any "
                   f"case (default: {DEFAULT_STRATEGY})")
    p.add_argument("--sensors", default="realistic", choices=list(GAS_ARRAYS),
                   help="realistic: the MQ sensors' lag, noise and ADC, standing 1 s at each "
                   "search target (default); ideal: the thesis' conditions, the concentration "
                   "at the robot with no lag, noise or dwell")
    p.add_argument("--max-time", metavar="S", default="600",
                   help="simulated time cap in seconds (default 600)")
    p.add_argument("--keep-agvs-working", action="store_true",
                   help="the scenario's AGVs keep working after the alarm (by default they "
                   "stop where they are)")
    add_localization_option(p)
    p.add_argument("--trace", metavar="FILE.csv",
                   help="write the time series (pose, raw and filtered readings, state)")
    add_common_options(p, "write a PNG of the floor, the gas field, the route and the path")
    add_quiet_option(p)
    p.set_defaults(run=cmd_patrol)


def cmd_patrol(args) -> int:
    plot = output(args.plot, ".png", "--plot")
    trace = output(args.trace, ".csv", "--trace")
    threshold = None if args.threshold is None else number(args.threshold, THRESHOLD,
                                                             "--threshold")
    leak_time = None if args.leak_time is None else number(args.leak_time, LEAK_TIME,
                                                           "--leak-time")
    max_time = number(args.max_time, MAX_TIME, "--max-time")
    args.search = any_case(args.search, [*STRATEGIES.names(), "all"])
    if args.search != "all" and args.search not in STRATEGIES:
        raise UsageError(f"--search: unknown strategy {args.search!r}; choose from "
                         f"{', '.join(STRATEGIES.names())} or all")
    scenario, source = load_scenario(args.layout or DEFAULT_PATROL)
    leak = parse_xy(args.leak, "--leak") if args.leak else None
    check_leak(scenario, scenario.leak if leak is None else leak, source)
    amr = load_amr(args.robot)
    check_map_budget(scenario, source, robot_radius_m(amr), amr_file(args.robot))
    check_steps(max_time, amr.controller.period_s, "--max-time")
    many = args.search == "all"
    names = sorted(STRATEGIES) if many else [args.search]
    progress = progress_bar("patrol, every search strategy", args.quiet) if many else None
    runs = []
    for name in names:   # one by one here, so that progress shows between them
        if progress is not None:
            progress(len(runs), len(names))
        runs.append(run_patrol(scenario, amr, leak=leak, leak_time_s=leak_time,
                               threshold=threshold, planner=args.planner, search=name,
                               seed=args.seed, max_time_s=max_time,
                               stop_agvs=False if args.keep_agvs_working else None,
                               localization=args.localization or "truth", uwb=uwb_of(args),
                               sensors=args.sensors, source=source))
    if progress is not None:
        progress(len(runs), len(names))
    if args.json:
        print(json.dumps({"results": [r.to_dict() for r in runs]} if many
                         else runs[0].to_dict()))
    else:
        for r in runs:
            print(_summary(r, Path(source).name))
    if trace is not None:
        if many:
            for r in runs:
                write_atomic(trace.with_name(f"{trace.stem}_{r.strategy}{trace.suffix}"),
                             r.trace_csv())
        else:
            write_atomic(trace, runs[0].trace_csv())
    if plot is not None:
        from factory_sim.viz.patrol_plot import plot_patrol
        for r in runs:
            path = plot.with_name(f"{plot.stem}_{r.strategy}{plot.suffix}") if many else plot
            plot_patrol(scenario, r, path)
    return 0


def _summary(r, name: str) -> str:
    d = r.to_dict()
    if not d["detected"]:
        late = d["leak_time_s"] >= d["sim_time_s"]
        return (f"{d['search']} on {name}: leak at {tuple(d['leak'])} not detected in "
                f"{d['sim_time_s']:.1f} s ({d['path_length_m']:.1f} m driven)"
                + (f"; the leak starts at {d['leak_time_s']:g} s, after the run's end "
                   "(--leak-time, --max-time)" if late else ""))
    text = (f"{d['search']} on {name}: detected at {d['detection_time_s']:.1f} s "
            f"(leak from {d['leak_time_s']:g} s); ")
    if d["found"]:
        text += (f"source declared at {d['found_time_s']:.1f} s, {d['source_error_m']:.2f} m "
                 "from the leak" + ("" if d["success"] else
                                    " (a miss: success is declaring it within 1 m, having come "
                                    "within 0.5 m)"))
    else:
        text += f"source not found by {d['sim_time_s']:.1f} s"
    text += (f"; ends {d['final_distance_to_source_m']:.2f} m from it, driven "
             f"{d['path_length_m']:.1f} m ({d['search_path_length_m']:.1f} m searching), "
             f"{count(d['collisions'], 'collision')}, {count(d['replans'], 'replan')}, "
             f"{d['speed_over_real_time']:.0f}x real time" + localization_text(d))
    fleet = d["fleet"]
    if fleet is not None:
        text += (f"; {count(fleet['agvs'], 'AGV')} delivered {count(fleet['delivered'], 'part')}"
                 + (f" and stopped at the alarm ({fleet['stopped_at_s']:.1f} s)"
                    if fleet["stopped_at_s"] is not None else ", working on") +
                 f", {count(fleet['collisions'], 'AGV collision')}")
    return text
