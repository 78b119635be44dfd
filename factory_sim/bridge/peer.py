"""The simulated robot as a UDP peer: each control step it sends its STATE (and a SCAN when one
is due) and it drives with the WHEELS datagrams its gate admits.

Two clocks. Real time: a step every 40 ms of wall time divided by `realtime_factor`, with the
latest admitted command; the watchdog stands the robot still once that command is `watchdog_s`
of simulated time old. Lockstep: one step per admitted command and none in between, so the run
is the same however fast or slow the controller and the machine are. A lockstep robot never
moves without a fresh command, so it needs no watchdog; it repeats its STATE (with a new sequence
number) every `resend_s` of wall time until a command comes, so a controller started later, or
one whose datagram was lost, finds it again. Each command must answer a STATE of the current
step (`Wheels.reply_to`), so a controller answering a repeat as well as the original still
moves the robot one step, and lockstep stays deterministic however the wall clock behaves.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from factory_sim.robot import Pose

from .gate import Bounds, Gate
from .link import Link
from .protocol import (
    FLAG_CONTACT,
    FLAG_WATCHDOG,
    SERIAL,
    WHEELS,
    State,
    Wheels,
    encode,
    new_session,
    next_seq,
)
from .robot import SimulatedRobot, scan_message

#: a command lasts this long in real time: five 40 ms steps, so four lost datagrams in a row
#: are ridden out and the fifth stops the robot, 5 cm on at the thesis' 0.267 m/s
WATCHDOG_S = 0.2
#: how often a lockstep robot waiting for a command repeats its STATE (wall time)
RESEND_S = 0.5
#: the longest the serving loop sleeps before looking at `stop` again (wall time)
POLL_S = 0.05


@dataclass(frozen=True)
class BridgeResult:
    """A bridge run: how far the robot went and what its gate did with the datagrams.

    `trace` has one row (t, x, y, theta) per step plus the start.
    """

    clock: str
    steps: int
    sim_time_s: float
    final_pose: Pose
    path_length_m: float
    collisions: int
    watchdog_stops: int
    received: int
    accepted: int
    dropped: dict
    sent: int
    trace: np.ndarray = field(repr=False)
    sessions: int = 0
    drop_notes: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The scalar outcome, JSON-ready."""
        return {"mode": "robot", "clock": self.clock, "steps": self.steps,
                "sim_time_s": round(self.sim_time_s, 3),
                "final_pose": [round(v, 4) for v in self.final_pose],
                "path_length_m": round(self.path_length_m, 4), "collisions": self.collisions,
                "watchdog_stops": self.watchdog_stops, "received": self.received,
                "accepted": self.accepted, "sessions": self.sessions,
                "dropped": dict(self.dropped), "drop_notes": dict(self.drop_notes),
                "sent": self.sent}


class RobotPeer:
    """The robot's side of the link without the socket: datagrams in through `receive`,
    datagrams out through `send`, real-time steps through `tick`.

    Its datagrams carry `session` (a fresh random one by default) and are numbered from
    `first_seq` on, wrapping at 2**32."""

    def __init__(self, robot: SimulatedRobot, send: Callable[[bytes], None], *,
                 peer: tuple[str, int] | None, lockstep: bool,
                 watchdog_s: float = WATCHDOG_S, session: int | None = None,
                 first_seq: int = 1) -> None:
        if not watchdog_s > 0:
            raise ValueError(f"watchdog_s must be > 0, got {watchdog_s}")
        self.robot = robot
        self.gate = Gate(frozenset({WHEELS}), peer,
                         bounds=Bounds(max_wheel_mps=robot.max_wheel_mps))
        self.lockstep = lockstep
        self.watchdog_steps = max(1, round(watchdog_s / robot.dt))
        self.command: Wheels | None = None
        self.stopped = not lockstep     # held still by the watchdog (real time only)
        self.watchdog_stops = 0
        self.sent = 0
        self._send = send
        self.session = new_session() if session is None else session
        self._seq = (first_seq - 1) % SERIAL
        self._published_step = -1
        self._command_step = 0
        self._rows = [[0.0, *robot.pose]]

    def receive(self, data: bytes, sender: tuple[str, int] | None = None) -> bool:
        """Pass one datagram through the gate; an admitted command is kept for the real-time
        steps, or in lockstep drives one step at once. Returns whether it was admitted."""
        msg = self.gate.admit(data, sender)
        if msg is None:
            return False
        self.command, self._command_step = msg, self.robot.steps
        if self.lockstep:
            self._step(msg.v_left_mps, msg.v_right_mps)
            self.publish()
        return True

    def tick(self) -> None:
        """One real-time step with the latest command, or standing still once it is stale."""
        fresh = (self.command is not None
                 and self.robot.steps - self._command_step < self.watchdog_steps)
        if not fresh and not self.stopped:
            self.watchdog_stops += 1
        self.stopped = not fresh
        if fresh:
            self._step(self.command.v_left_mps, self.command.v_right_mps)
        else:
            self._step(0.0, 0.0)
        self.publish()

    def publish(self) -> None:
        """Send the STATE of the current step and the SCAN due at it, if any."""
        r = self.robot
        flags = (FLAG_WATCHDOG if self.stopped else 0) | (FLAG_CONTACT if r.contact else 0)
        seq = self._next_seq()
        if self.lockstep:   # a command must answer a STATE of this step
            first = seq if r.steps != self._published_step else self.gate.reply_window[0]
            self.gate.reply_window = (first, seq)
            self._published_step = r.steps
        self._emit(State(seq, r.t_s, *r.pose, *r.applied, self.gate.ack, flags,
                         tuple(float(v) for v in r.gas_pct), self.session))
        scan = r.scan()
        if scan is not None:
            self._emit(scan_message(self._next_seq(), scan)._replace(session=self.session))

    def result(self) -> BridgeResult:
        trace = np.array(self._rows, dtype=float)
        r = self.robot
        return BridgeResult(
            clock="lockstep" if self.lockstep else "realtime", steps=r.steps,
            sim_time_s=r.t_s, final_pose=r.pose,
            path_length_m=float(np.hypot(*np.diff(trace[:, 1:3], axis=0).T).sum()),
            collisions=r.collisions, watchdog_stops=self.watchdog_stops,
            received=self.gate.received, accepted=self.gate.accepted,
            dropped=dict(self.gate.dropped), sent=self.sent, trace=trace,
            sessions=self.gate.sessions, drop_notes=dict(self.gate.notes))

    def _step(self, v_left_mps: float, v_right_mps: float) -> None:
        self.robot.step(v_left_mps, v_right_mps)
        self._rows.append([self.robot.t_s, *self.robot.pose])

    def _next_seq(self) -> int:
        self._seq = next_seq(self._seq)
        return self._seq

    def _emit(self, msg) -> None:
        self._send(encode(msg))
        self.sent += 1


def serve_robot(peer: RobotPeer, link: Link, *, realtime_factor: float = 1.0,
                max_time_s: float | None = None, stop: threading.Event | None = None,
                resend_s: float = RESEND_S) -> BridgeResult:
    """Run the peer on `link` until `max_time_s` of simulated time, `stop` is set or Ctrl-C.

    Ctrl-C is how a user ends a bridge, so it ends the run normally, with its result.
    """
    if not (math.isfinite(realtime_factor) and realtime_factor > 0):
        raise ValueError(f"realtime_factor must be > 0, got {realtime_factor}")
    robot = peer.robot
    max_steps = math.inf if max_time_s is None else math.floor(max_time_s / robot.dt + 1e-9)

    def running() -> bool:
        return robot.steps < max_steps and not (stop is not None and stop.is_set())

    peer.publish()
    try:
        if peer.lockstep:
            _lockstep(peer, link, running, max_steps, resend_s)
        else:
            _realtime(peer, link, running, robot.dt / realtime_factor)
    except KeyboardInterrupt:
        pass
    return peer.result()


def _lockstep(peer: RobotPeer, link: Link, running, max_steps, resend_s: float) -> None:
    last_heard = time.monotonic()
    while running():
        for data, sender in link.receive(min(resend_s, POLL_S)):
            if peer.receive(data, sender):
                last_heard = time.monotonic()
                if peer.robot.steps >= max_steps:
                    return
        if time.monotonic() - last_heard >= resend_s:
            peer.publish()
            last_heard = time.monotonic()


def _realtime(peer: RobotPeer, link: Link, running, period_s: float) -> None:
    next_tick = time.monotonic() + period_s
    while running():
        wait = next_tick - time.monotonic()
        if wait > 0:
            for data, sender in link.receive(min(wait, POLL_S)):
                peer.receive(data, sender)
            continue
        peer.tick()
        next_tick += period_s
        if time.monotonic() > next_tick + period_s:   # fell behind: carry on, do not rush
            next_tick = time.monotonic() + period_s
