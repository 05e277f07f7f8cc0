"""Serving a view: one page on a loopback address, the same bytes as the written file; other hosts refused."""

from __future__ import annotations

import threading
import urllib.error
import urllib.request

import pytest

pytest.importorskip("meshcat")

from robocrane.errors import InvalidInputError  # noqa: E402
from robocrane.viewer import show  # noqa: E402
from robocrane.viewer.serve import serve  # noqa: E402


def test_serves_the_static_page(crane) -> None:
    vis = show(crane, crane.home)
    server = serve(vis, 0, "localhost")
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        assert server.url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(server.url, timeout=10) as response:
            assert response.headers["Content-Type"] == "text/html; charset=utf-8"
            assert response.read() == vis.static_html().encode("utf-8")
        with pytest.raises(urllib.error.HTTPError) as err:
            urllib.request.urlopen(server.url + "main.min.js", timeout=10)
        assert err.value.code == 404
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


@pytest.mark.parametrize(("host", "port", "message"), [
    ("0.0.0.0", 0, "the view is served on a loopback address (127.0.0.1 to 127.255.255.254, or localhost), "
                   "got '0.0.0.0'"),
    ("example.org", 0, "the view is served on a loopback address (127.0.0.1 to 127.255.255.254, or localhost), "
                       "got 'example.org'"),
    ("127.0.0.1", 70000, "port must be an int from 0 to 65535, got 70000"),
    ("127.0.0.1", True, "port must be an int from 0 to 65535, got True"),
])
def test_refused(crane, host, port, message) -> None:
    with pytest.raises(InvalidInputError) as err:
        serve(show(crane, crane.home), port, host)
    assert str(err.value) == message
