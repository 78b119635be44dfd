"""`factory-sim udp`: the simulated robot as a UDP peer, or our controller driving a robot over
UDP (docs/udp.md)."""

from __future__ import annotations

import json
import math
import sys
import threading

from factory_sim.bridge import (
    WATCHDOG_S,
    BridgeError,
    Link,
    RemoteDriver,
    RobotPeer,
    SimulatedRobot,
    check_route,
    open_socket,
    parse_address,
    require_loopback,
    serve_controller,
    serve_robot,
)
from factory_sim.config.shipped import load_amr, load_scenario
from factory_sim.missions.patrol import check_leak

from .common import UsageError, output, parse_xy, seed
from .nav_cmds import parse_route
from .patrol_cmd import DEFAULT_PATROL
from .signals import stop_event_on_signals

#: the robot listens on one port and the controller on the next, so both run with no arguments
ROBOT_PORT, CONTROLLER_PORT = 5005, 5006
MAX_REALTIME_FACTOR = 1000.0
MAX_WATCHDOG_S = 60.0
#: options that only one mode uses, refused in the other rather than silently ignored
_ROBOT_ONLY = ("leak", "leak_time", "lockstep", "realtime_factor", "watchdog", "scan")
_CONTROLLER_ONLY = ("route",)


def add_parsers(sub) -> None:
    """The `udp` sub-command."""
    p = sub.add_parser("udp", help="the simulated robot as a UDP peer, or drive one over UDP",
                       description="As robot (the default) the simulated AMR sends its pose, "
                       "gas readings and optionally LIDAR scans every 40 ms step and applies "
                       "the wheel speeds it receives. As controller our point follower drives "
                       "a remote robot through the working route from the poses it reports. "
                       "The datagrams are described in docs/udp.md.")
    p.add_argument("--mode", choices=["robot", "controller"], default="robot",
                   help="be the robot (default) or the controller")
    p.add_argument("--listen", metavar="HOST:PORT",
                   help=f"where to receive (default 127.0.0.1:{ROBOT_PORT} as robot, "
                   f"127.0.0.1:{CONTROLLER_PORT} as controller); loopback only unless "
                   "--allow-remote")
    p.add_argument("--peer", metavar="HOST:PORT",
                   help="where to send, and the only sender listened to (default: the other "
                   "mode's --listen)")
    p.add_argument("--allow-remote", action="store_true",
                   help="allow --listen and --peer addresses beyond this machine")
    p.add_argument("--layout", help=f"scenario YAML (default: {DEFAULT_PATROL}): the robot's "
                   "floor, or the controller's route")
    p.add_argument("--robot", help="AMR YAML (default: thesis_amr.yaml)")
    p.add_argument("--route", metavar='"x,y;x,y;..."',
                   help="controller: the working route's waypoints (default: the layout's)")
    p.add_argument("--leak", metavar="X,Y",
                   help="robot: leak position in metres (default: the layout's)")
    p.add_argument("--leak-time", metavar="T", type=float,
                   help="robot: when the leak starts, in seconds (default: the layout's)")
    clock = p.add_mutually_exclusive_group()
    clock.add_argument("--lockstep", action="store_true",
                       help="robot: one step per command datagram, deterministic")
    clock.add_argument("--realtime-factor", metavar="F", type=float,
                       help="robot: run F times real time (default 1: a step every 40 ms)")
    p.add_argument("--watchdog", metavar="S", type=float,
                   help=f"robot: stop when the latest command is S simulated seconds old "
                   f"(default {WATCHDOG_S:g})")
    p.add_argument("--scan", action="store_true", help="robot: send the LIDAR scans too")
    p.add_argument("--max-time", metavar="S", type=float,
                   help="stop after S simulated seconds (default: run until Ctrl-C; a "
                   "controller also stops at the route's end)")
    p.add_argument("--seed", type=seed, default=0,
                   help="seed of the robot's random numbers (default 0)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout at the end")
    p.add_argument("--plot", metavar="FILE.png",
                   help="write a PNG of the floor and the path the robot drove")
    p.set_defaults(run=cmd_udp)


def cmd_udp(args) -> int:
    plot = output(args.plot, ".png", "--plot")
    robot_mode = args.mode == "robot"
    for name in _CONTROLLER_ONLY if robot_mode else _ROBOT_ONLY:
        value = getattr(args, name)
        if value is not None and value is not False:
            option = "--" + name.replace("_", "-")
            raise UsageError(f"{option}: only for --mode "
                             f"{'controller' if robot_mode else 'robot'}")
    if args.lockstep and args.watchdog is not None:
        raise UsageError("--watchdog: only in real time (a lockstep robot never moves without "
                         "a fresh command)")
    _check_range(args.realtime_factor, "--realtime-factor", MAX_REALTIME_FACTOR)
    _check_range(args.watchdog, "--watchdog", MAX_WATCHDOG_S)
    _check_range(args.max_time, "--max-time", math.inf)
    if args.leak_time is not None and not 0.0 <= args.leak_time < 1e9:
        raise UsageError(f"--leak-time: must be a time >= 0 s, got {args.leak_time:g}")
    mine, theirs = ((ROBOT_PORT, CONTROLLER_PORT) if robot_mode
                    else (CONTROLLER_PORT, ROBOT_PORT))
    try:
        listen = parse_address(args.listen or f"127.0.0.1:{mine}", "--listen")
        peer = parse_address(args.peer or f"127.0.0.1:{theirs}", "--peer")
        if peer[1] == 0:
            raise BridgeError("--peer: give the peer's port (0 is not one)")
        if not args.allow_remote:
            require_loopback(peer, "--peer", "--allow-remote")
        scenario, source = load_scenario(args.layout or DEFAULT_PATROL)
        amr = load_amr(args.robot)
        if robot_mode:
            leak = parse_xy(args.leak, "--leak") if args.leak else scenario.leak
            if leak is not None:
                leak = check_leak(scenario, leak, source)
            leak_time = scenario.leak_time_s if args.leak_time is None else args.leak_time
            robot = SimulatedRobot(scenario, amr, leak=leak, leak_time_s=leak_time,
                                   seed=args.seed, scans=args.scan)
        else:
            waypoints = scenario.route if args.route is None else parse_route(args.route)
            if not waypoints:
                raise UsageError(f"{source}: the layout has no route; give one (--route)")
            floor = (scenario.bounds_min, scenario.bounds_max)
            try:
                check_route(floor, waypoints)
            except ValueError as err:
                raise UsageError(f"{'--route' if args.route else source}: {err}") from None
        link = Link(open_socket(listen, allow_remote=args.allow_remote, option="--listen",
                                permission="--allow-remote"), peer)
    except BridgeError as err:
        raise UsageError(str(err)) from None
    try:
        host, port = link.address
        clock = "lockstep" if args.lockstep else f"{args.realtime_factor or 1.0:g}x real time"
        print(f"factory-sim udp: {args.mode} on {host}:{port}, peer {peer[0]}:{peer[1]}"
              + (f", {clock}" if robot_mode else "") + "; Ctrl-C to stop",
              file=sys.stderr, flush=True)
        stop = threading.Event()   # SIGTERM ends the run with its summary, as Ctrl-C does
        with stop_event_on_signals(stop):
            if robot_mode:
                bridge = RobotPeer(robot, link.send, peer=peer, lockstep=args.lockstep,
                                   watchdog_s=args.watchdog or WATCHDOG_S)
                result = serve_robot(bridge, link,
                                     realtime_factor=args.realtime_factor or 1.0,
                                     max_time_s=args.max_time, stop=stop)
            else:
                driver = RemoteDriver(amr, waypoints, link.send, peer=peer, floor=floor)
                result = serve_controller(driver, link, max_time_s=args.max_time, stop=stop)
    finally:
        link.close()
    d = result.to_dict()
    print(json.dumps(d) if args.json else _summary(d))
    if plot is not None:
        from factory_sim.viz.bridge_plot import plot_bridge
        plot_bridge(scenario, result, plot)
    return 0


def _check_range(value: float | None, option: str, high: float) -> None:
    if value is not None and not (math.isfinite(value) and 0.0 < value <= high):
        raise UsageError(f"{option}: must be > 0" + ("" if math.isinf(high) else
                                                     f" and <= {high:g}") + f", got {value:g}")


def _summary(d: dict) -> str:
    notes = d["drop_notes"]
    dropped = ", ".join(f"{n} {reason}" + (f" (first: {notes[reason]})" if reason in notes
                                           else "")
                        for reason, n in d["dropped"].items() if n) or "none"
    link = (f"datagrams: {d['received']} received, {d['accepted']} accepted in "
            f"{d['sessions']} peer sessions, {d['sent']} sent; dropped: {dropped}")
    if d["mode"] == "robot":
        return (f"robot: {d['steps']} steps ({d['sim_time_s']:.2f} s simulated, "
                f"{d['clock']}), drove {d['path_length_m']:.2f} m, {d['collisions']} "
                f"collisions, {d['watchdog_stops']} watchdog stops; {link}")
    end = "reached the route's end" if d["reached"] else "did not reach the route's end"
    return (f"controller: {end} after {d['states']} states ({d['sim_time_s']:.2f} s on the "
            f"robot's clock), {d['scans']} scans; {link}")
