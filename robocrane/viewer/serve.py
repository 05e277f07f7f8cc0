"""Serving a view on this machine: the page of ``vis.static_html()`` over HTTP on a loopback address.

The page is self-contained (meshcat's viewer script and the scene are inside it), so the server answers
one path, ``/``, with it; nothing else is served. For a live scene that Python keeps changing, draw into
``meshcat.Visualizer()`` (meshcat's own server) instead.
"""

from __future__ import annotations

import ipaddress
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

from robocrane.errors import InvalidInputError, RobocraneError

__all__ = ["ViewServer", "serve"]


class ViewServer(ThreadingHTTPServer):
    """An HTTP server of one page.

    Attributes:
        page: The HTML page (UTF-8 bytes).
        url: Where a browser opens it.
    """

    daemon_threads = True

    def __init__(self, page: bytes, host: str, port: int) -> None:
        self.page = page
        super().__init__((host, port), _PageHandler)
        self.url = f"http://{host}:{self.server_address[1]}/"


class _PageHandler(BaseHTTPRequestHandler):
    server: ViewServer

    def do_GET(self) -> None:  # noqa: N802 - http.server's name
        if self.path.split("?")[0] not in ("/", "/index.html"):
            self.send_error(404, "robocrane view serves one page, at /")
            return
        self.send_response(200)
        self.send_header("Content-Type", "text/html; charset=utf-8")
        self.send_header("Content-Length", str(len(self.server.page)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(self.server.page)

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - http.server's signature
        """Quiet: the command line prints the URL once and nothing per request."""


def serve(vis: Any, port: int = 0, host: str = "127.0.0.1") -> ViewServer:
    """A server of ``vis.static_html()`` on ``host:port`` (0: a free port); call ``serve_forever()`` on it.

    Args:
        vis: A meshcat visualizer (the return of :func:`~robocrane.viewer.show` or ``show_lift``).
        port: TCP port, 0 for any free one.
        host: An IPv4 loopback address or "localhost" (the view is for this machine).

    Raises:
        InvalidInputError: For a host that is not a loopback address or a port outside 0-65535.
        RobocraneError: When the port cannot be bound (in use).
    """
    host = "127.0.0.1" if host == "localhost" else host
    try:
        address = ipaddress.ip_address(host)
    except ValueError:
        address = None
    loopback = isinstance(address, ipaddress.IPv4Address) and address.is_loopback
    if not loopback:
        raise InvalidInputError(f"the view is served on a loopback address (127.0.0.1 to 127.255.255.254, or "
                                f"localhost), got {host!r}")
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise InvalidInputError(f"port must be an int from 0 to 65535, got {port!r}")
    try:
        return ViewServer(vis.static_html().encode("utf-8"), host, port)
    except OSError as exc:
        raise RobocraneError(f"cannot serve the view on {host}:{port}: {exc.strerror or exc}") from None
