"""The HTTP side of the control application: the page's files, and who may open the WebSocket.

The files are the package's `static/` folder, read once; only those names are served, so no
path a browser sends can reach anything else. A WebSocket may be opened only from this page:
its `Origin` must be the server itself, and on a loopback address the `Host` must name a
loopback host too, so neither another site open in the same browser nor a DNS name re-pointed
at 127.0.0.1 can drive the robot.
"""

from __future__ import annotations

import ipaddress
from http import HTTPStatus
from importlib import resources

from websockets.datastructures import Headers
from websockets.http11 import Request, Response

WS_PATH = "/ws"
TYPES = {".html": "text/html; charset=utf-8", ".css": "text/css; charset=utf-8",
         ".js": "text/javascript; charset=utf-8", ".svg": "image/svg+xml"}


def load_static() -> dict[str, tuple[bytes, str]]:
    """URL path -> (body, content type) for every file of `static/`; "/" is index.html."""
    folder = resources.files("factory_sim.hmi") / "static"
    files = {}
    for entry in folder.iterdir():
        kind = TYPES.get("." + entry.name.rpartition(".")[2])
        if entry.is_file() and kind is not None:
            files[f"/static/{entry.name}"] = (entry.read_bytes(), kind)
    files["/"] = files["/static/index.html"]
    return files


class Gate:
    """Answers plain HTTP requests with the page's files and vets WebSocket upgrades."""

    def __init__(self, files: dict[str, tuple[bytes, str]], loopback: bool) -> None:
        self.files = files
        self.loopback = loopback

    def __call__(self, connection, request: Request) -> Response | None:
        path = request.path.partition("?")[0]
        if path == WS_PATH:
            return self._vet_upgrade(request)
        if path not in self.files:
            return _response(HTTPStatus.NOT_FOUND, b"not found\n", "text/plain; charset=utf-8")
        body, kind = self.files[path]
        return _response(HTTPStatus.OK, body, kind)

    def _vet_upgrade(self, request: Request) -> Response | None:
        hosts, origins = (request.headers.get_all(name) for name in ("Host", "Origin"))
        if len(hosts) > 1 or len(origins) > 1:   # which one would a proxy have checked?
            return _response(HTTPStatus.FORBIDDEN, b"more than one Host or Origin header\n",
                             "text/plain")
        host = hosts[0] if hosts else ""
        if self.loopback and not _is_loopback_name(_hostname(host)):
            return _response(HTTPStatus.FORBIDDEN, b"host not allowed\n", "text/plain")
        if origins and origins[0] != f"http://{host}":
            return _response(HTTPStatus.FORBIDDEN, b"origin not allowed\n", "text/plain")
        return None


def _hostname(host: str) -> str:
    """The name in a Host header, without its port ("[::1]:80" -> "[::1]")."""
    if host.startswith("["):
        return host[:host.find("]") + 1]
    return host.partition(":")[0]


def _is_loopback_name(name: str) -> bool:
    if name == "localhost":
        return True
    try:
        return ipaddress.ip_address(name.strip("[]")).is_loopback
    except ValueError:
        return False


def _response(status: HTTPStatus, body: bytes, kind: str) -> Response:
    headers = Headers([("Content-Type", kind), ("Content-Length", str(len(body))),
                       ("Cache-Control", "no-store"), ("X-Content-Type-Options", "nosniff"),
                       ("Content-Security-Policy",
                        "default-src 'self'; connect-src 'self'; img-src 'self' data:"),
                       ("Connection", "close")])
    return Response(status.value, status.phrase, headers, body)
