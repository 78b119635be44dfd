"""An external controller for the factory-sim UDP bridge, in the standard library and numpy only.

It drives the simulated robot of `factory-sim udp`, or any robot speaking the datagrams of
docs/udp.md, through a list of waypoints: each STATE it receives is answered with one WHEELS
datagram that steers towards the next point of the route. It deliberately does not import
factory_sim: the datagram format is all a controller needs. Run the two side by side:

    factory-sim udp --lockstep
    python examples/udp_client.py --route "3,1.2;6.5,1.3;7,3;7,5.5"

It prints its address first (useful with --listen 127.0.0.1:0) and one JSON line at the end.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import secrets
import socket
import struct
import sys

import numpy as np

MAGIC, VERSION = b"FS", 2
STATE, SCAN, WHEELS = 1, 2, 3
HEADER = struct.Struct("<2sBBII")         # magic, version, type, session, sequence number
SERIAL = 2 ** 32                          # sequence numbers wrap here
STATE_BODY = struct.Struct("<6dIHH")      # t, x, y, theta, v_left, v_right, ack, flags, n_gas
WHEELS_BODY = struct.Struct("<2dI")       # v_left, v_right, the STATE answered

WHEEL_BASE_M = 0.255      # the thesis AMR's distance between the wheels
SPEED_MPS = 0.25          # cruising speed
GAIN_PER_S = 3.0          # turn rate per radian of heading error
MAX_TURN_RADPS = 3.0      # keeps every wheel under the bridge's 0.713 m/s limit
SPACING_M = 0.20          # the route is sampled this finely
REACHED_M = 0.10          # move on to the next point within this distance
GOAL_M = 0.03             # stop within this distance of the last point
SLOW_DOWN_M = 0.15        # slow down linearly within this distance of the last point


def address(text: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    return socket.gethostbyname(host), int(port)


def parse_state(data: bytes) -> dict | None:
    """The STATE in `data`, or None for anything else (a SCAN, or a malformed datagram)."""
    if len(data) < HEADER.size + STATE_BODY.size:
        return None
    magic, version, kind, session, seq = HEADER.unpack_from(data)
    if magic != MAGIC or version != VERSION or kind != STATE:
        return None
    t, x, y, theta, _vl, _vr, ack, flags, n_gas = STATE_BODY.unpack_from(data, HEADER.size)
    gas_at = HEADER.size + STATE_BODY.size
    if len(data) != gas_at + 4 * n_gas:
        return None
    gas = np.frombuffer(data, dtype="<f4", offset=gas_at)
    values = np.array([t, x, y, theta, *gas])
    if not np.isfinite(values).all():
        return None
    return {"session": session, "seq": seq, "t": t, "pose": (x, y, theta), "ack": ack,
            "flags": flags, "gas": gas.tolist()}


def newer(seq: int, than: int) -> bool:
    """Serial-number order (RFC 1982): `seq` is less than half the number space ahead."""
    return 0 < (seq - than) % SERIAL < SERIAL // 2


def wheels(session: int, seq: int, reply_to: int, v_left: float, v_right: float) -> bytes:
    """A WHEELS datagram of our session answering the STATE numbered `reply_to`."""
    return (HEADER.pack(MAGIC, VERSION, WHEELS, session, seq)
            + WHEELS_BODY.pack(v_left, v_right, reply_to))


def route_points(start, waypoints, spacing_m: float = SPACING_M) -> np.ndarray:
    """Points every `spacing_m` along the straight legs from `start` through `waypoints`."""
    corners = np.vstack([start, waypoints])
    out = [corners[:1]]
    for a, b in itertools.pairwise(corners):
        n = max(1, math.ceil(np.linalg.norm(b - a) / spacing_m))
        out.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
    return np.vstack(out)


def steer(pose, target, last: bool) -> tuple[float, float]:
    """Wheel speeds heading for `target`, slowing down for the last point."""
    x, y, theta = pose
    dx, dy = target[0] - x, target[1] - y
    error = (math.atan2(dy, dx) - theta + math.pi) % (2 * math.pi) - math.pi
    omega = max(-MAX_TURN_RADPS, min(MAX_TURN_RADPS, GAIN_PER_S * error))
    speed = SPEED_MPS
    if last:
        speed *= min(1.0, math.hypot(dx, dy) / SLOW_DOWN_M)
    return speed - 0.5 * omega * WHEEL_BASE_M, speed + 0.5 * omega * WHEEL_BASE_M


def drive(sock: socket.socket, bridge: tuple[str, int], waypoints, timeout_s: float) -> dict:
    """Answer each STATE from `bridge` with a command until the last waypoint is reached."""
    sock.settimeout(timeout_s)
    session = secrets.randbits(32)     # ours: a fresh one each run, so the robot takes us anew
    route, i, seq, states, scans = None, 0, 0, 0, 0
    robot_session = last_seq = None
    while True:
        try:
            data, sender = sock.recvfrom(65535)
        except TimeoutError:
            return {"reached": False, "error": f"no STATE for {timeout_s:g} s",
                    "states": states, "scans": scans}
        if sender != bridge:
            continue
        if len(data) >= HEADER.size and data[3] == SCAN:
            scans += 1
        state = parse_state(data)
        if state is None:
            continue
        if state["session"] == robot_session and not newer(state["seq"], last_seq):
            continue            # a duplicate or overtaken STATE (a new session is a restart)
        robot_session, last_seq, states = state["session"], state["seq"], states + 1
        pose = state["pose"]
        if route is None:       # lay the route from where the robot is
            route = route_points(pose[:2], waypoints)
        while i < len(route) - 1 and math.dist(pose[:2], route[i]) < REACHED_M:
            i += 1
        last = i == len(route) - 1
        seq = (seq + 1) % SERIAL
        if last and math.dist(pose[:2], route[i]) < GOAL_M:
            sock.sendto(wheels(session, seq, last_seq, 0.0, 0.0), bridge)
            return {"reached": True, "states": states, "scans": scans, "t_s": state["t"],
                    "final_pose": [round(v, 4) for v in pose]}
        sock.sendto(wheels(session, seq, last_seq, *steer(pose, route[i], last)), bridge)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bridge", default="127.0.0.1:5005", help="the robot's HOST:PORT")
    parser.add_argument("--listen", default="127.0.0.1:5006", help="this client's HOST:PORT")
    parser.add_argument("--route", default="3,1.2;6.5,1.3;7,3;7,5.5",
                        help='waypoints "x,y;x,y;..." in metres')
    parser.add_argument("--timeout", type=float, default=5.0,
                        help="give up after this many seconds without a STATE")
    args = parser.parse_args(argv)
    waypoints = np.array([[float(v) for v in p.split(",")] for p in args.route.split(";")])
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(address(args.listen))
    host, port = sock.getsockname()
    print(f"listening on {host}:{port}", flush=True)
    with sock:
        outcome = drive(sock, address(args.bridge), waypoints, args.timeout)
    print(json.dumps(outcome), flush=True)
    return 0 if outcome["reached"] else 1


if __name__ == "__main__":
    sys.exit(main())
