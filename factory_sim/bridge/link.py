"""The UDP socket under the bridge: addresses, loopback-only listening, sending and draining.

IPv4 only. The socket never listens beyond this machine unless the caller says so: a bridge
drives a robot, and a port open to the network would let anyone on it do the same.
"""

from __future__ import annotations

import ipaddress
import selectors
import socket

from factory_sim.errors import FactorySimError

from .protocol import MAX_DATAGRAM

#: datagrams read per `receive` at most, so a flood cannot hold off the control step
MAX_BATCH = 256


class BridgeError(FactorySimError, ValueError):
    """An address or socket the bridge cannot use, said in one line."""


def parse_address(text: str, option: str) -> tuple[str, int]:
    """'HOST:PORT' -> (numeric IPv4 address, port); the message names `option` when it is not."""
    host, sep, port_text = text.rpartition(":")
    if not sep or not host:
        raise BridgeError(f"{option}: {text!r} is not an address (write HOST:PORT)")
    try:
        port = int(port_text)
    except ValueError:
        raise BridgeError(f"{option}: {port_text!r} in {text!r} is not a port number") from None
    if not 0 <= port <= 65535:
        raise BridgeError(f"{option}: port {port} is outside 0-65535")
    try:
        info = socket.getaddrinfo(host, port, socket.AF_INET, socket.SOCK_DGRAM)
    except (socket.gaierror, UnicodeError):
        raise BridgeError(f"{option}: cannot resolve host {host!r} to an IPv4 address") from None
    return info[0][4][0], port


def require_loopback(address: tuple[str, int], option: str,
                     permission: str = "allow_remote") -> None:
    """A BridgeError unless `address` is on this machine (127.0.0.0/8). `option` and
    `permission` are what the caller calls the address and the leave to reach further."""
    if not ipaddress.ip_address(address[0]).is_loopback:
        raise BridgeError(f"{option}: {address[0]} is not a loopback address; reaching beyond "
                          f"this machine needs {permission}")


def open_socket(address: tuple[str, int], *, allow_remote: bool = False,
                option: str = "address", permission: str = "allow_remote") -> socket.socket:
    """A non-blocking UDP socket bound to `address`; a non-loopback address needs
    `allow_remote`. No SO_REUSEADDR, so a port another program holds is an error here."""
    host, port = address
    if not allow_remote:
        require_loopback(address, option, permission)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind((host, port))
    except OSError as err:
        sock.close()
        raise BridgeError(f"{option}: cannot listen on {host}:{port}: "
                          f"{err.strerror or err}") from None
    sock.setblocking(False)
    return sock


class Link:
    """One socket talking to one peer: `send` to it, `receive` whatever arrives."""

    def __init__(self, sock: socket.socket, peer: tuple[str, int]) -> None:
        self.sock = sock
        self.peer = peer
        self.sent = 0
        self.send_errors = 0
        self._buffer = bytearray(MAX_DATAGRAM + 1)
        self._selector = selectors.DefaultSelector()
        self._selector.register(sock, selectors.EVENT_READ)

    @property
    def address(self) -> tuple[str, int]:
        """Where the socket listens (the real port when it was bound to port 0)."""
        return self.sock.getsockname()

    def send(self, data: bytes) -> None:
        """Send one datagram; a peer that is not there yet is not an error (UDP has no link)."""
        try:
            self.sock.sendto(data, self.peer)
            self.sent += 1
        except OSError:
            self.send_errors += 1

    def receive(self, timeout_s: float) -> list[tuple[bytes, tuple[str, int]]]:
        """The datagrams waiting, after up to `timeout_s` for the first, with their senders."""
        if not self._selector.select(max(timeout_s, 0.0)):
            return []
        out = []
        view = memoryview(self._buffer)
        for _ in range(MAX_BATCH):
            try:
                n, sender = self.sock.recvfrom_into(self._buffer)
            except (BlockingIOError, InterruptedError):
                break
            except ConnectionRefusedError:   # an ICMP echo of an earlier send: nothing to read
                continue
            out.append((bytes(view[:n]), sender))
        return out

    def close(self) -> None:
        self._selector.close()
        self.sock.close()
