"""``rapidmove explore`` as a server: this machine only, its own pages only, and its refusals."""

import http.client
import socket
import sys

import pytest

from rapidmove.cli import main
from rapidmove.errors import ParameterError

pytest.importorskip("bokeh")


def _get(port, path, headers=None):
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    connection.request("GET", path, headers=headers or {})
    response = connection.getresponse()
    return response.status, response.read().decode("utf-8", "replace")


def test_it_serves_the_page_on_the_port_it_printed(explorer):
    status, body = _get(explorer.port, "/")
    assert status == 200
    assert "<title>rapidmove explore</title>" in body
    assert any("compiled and warmed up" in line for line in explorer.lines)  # before the URL


def _listening_addresses(port):
    """Local addresses of the sockets listening on ``port`` (Linux's /proc/net/tcp, tcp6)."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = open(table).read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.split(":")
            if state == "0A" and int(hex_port, 16) == port:  # 0A: LISTEN
                found.append(address)
    return found


def test_it_listens_on_the_loopback_address_only(explorer):
    addresses = _listening_addresses(explorer.port)
    if not addresses:
        pytest.skip("no /proc/net/tcp on this system")
    assert addresses == ["0100007F"]  # 127.0.0.1, and no IPv6 or wildcard socket
    try:
        own = {info[4][0] for info in socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET)}
    except socket.gaierror:
        own = set()
    for address in own - {"127.0.0.1"}:
        with pytest.raises(OSError):
            socket.create_connection((address, explorer.port), timeout=5).close()


def test_a_page_of_another_site_cannot_open_its_websocket(explorer):
    headers = {"Connection": "Upgrade", "Upgrade": "websocket", "Sec-WebSocket-Version": "13",
               "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ=="}
    status, _ = _get(explorer.port, "/ws", dict(headers, Origin="http://evil.example"))
    assert status == 403
    for own in (f"http://127.0.0.1:{explorer.port}", f"http://localhost:{explorer.port}"):
        status, _ = _get(explorer.port, "/ws", dict(headers, Origin=own))
        assert status == 101  # its own pages' origins: the upgrade is accepted


@pytest.mark.parametrize("path", ["/etc/passwd", "/static/../../../../etc/passwd",
                                  "/static/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "/../pyproject.toml"])
def test_no_file_outside_its_own_scripts_is_served(explorer, path):
    status, body = _get(explorer.port, path)
    assert status in (403, 404)
    assert "root:" not in body and "[project]" not in body


def test_a_port_in_use_is_refused_in_one_line(capsys):
    from rapidmove.explore import make_server

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(ParameterError, match=f"port: got {port}; it is in use"):
            make_server(port)
        assert main(["explore", "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: --port: got {port}; it is in use on 127.0.0.1")
    assert err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize("port", ["70000", "-1", "http", "1.5"])
def test_a_bad_port_is_a_usage_error(port, capsys):
    assert main(["explore", "--port", port]) == 2
    err = capsys.readouterr().err
    assert "--port" in err and "expected a whole number from 0 to 65535" in err
    assert err.count("\n") == 1


def test_without_bokeh_it_says_what_to_install(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "bokeh", None)  # import bokeh fails
    assert main(["explore"]) == 2
    err = capsys.readouterr().err
    assert err == 'error: explore: needs Bokeh, which is not installed (pip install "rapidmove[explore]")\n'
