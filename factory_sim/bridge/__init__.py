"""The UDP bridge (thesis §4.1, Figs. 4.3 and 4.21): the simulated robot as a UDP peer that
sends its pose, gas readings and scans and obeys wheel speeds, and the reverse mode in which our
point follower drives any robot that speaks the same datagrams (docs/udp.md)."""

from .controller import RemoteDriver, RemoteDriveResult, check_route, serve_controller
from .gate import REASONS, Bounds, Gate
from .link import BridgeError, Link, open_socket, parse_address, require_loopback
from .peer import RESEND_S, WATCHDOG_S, BridgeResult, RobotPeer, serve_robot
from .robot import SimulatedRobot, wheel_limit_mps

__all__ = [
    "REASONS",
    "RESEND_S",
    "WATCHDOG_S",
    "Bounds",
    "BridgeError",
    "BridgeResult",
    "Gate",
    "Link",
    "RemoteDriveResult",
    "RemoteDriver",
    "RobotPeer",
    "SimulatedRobot",
    "check_route",
    "open_socket",
    "parse_address",
    "require_loopback",
    "serve_controller",
    "serve_robot",
    "wheel_limit_mps",
]
