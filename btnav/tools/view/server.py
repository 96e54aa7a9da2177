"""The view's HTTP server (standard library only): the page, the JSON endpoints and Server-Sent Events.

Routes are a fixed table and the page is assembled in memory at start, so nothing a request says ever
names a file. Bound to a loopback address it answers only requests whose Host is a loopback name or this
machine's own name (no DNS rebinding); bound to any other address it needs the token printed at start on
every request, as ``?token=`` or ``Authorization: Bearer``. Stopping the robot is a POST, and a POST from
another origin is refused.
"""

from __future__ import annotations

import contextlib
import hmac
import ipaddress
import math
import secrets
import socket
import sys
import threading
import time
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any, Protocol
from urllib.parse import parse_qs, urlsplit

from btnav.errors import UsageError
from btnav.tools.view.hub import Hub, encode
from btnav.tools.view.recording import Recording

STYLES = ("style.css",)
SCRIPTS = ("util.js", "mapview.js", "treeview.js", "sensors.js", "events.js", "app.js")
#: Streams open at once; more are answered 503 (each holds a thread).
MAX_STREAMS = 32
#: A stream with nothing new sends a comment this often, so proxies and browsers keep it open.
KEEPALIVE_S = 15.0
#: How long GET /api/snapshot waits for a run's first tick before answering 503.
FIRST_TICK_S = 5.0
#: A recorded trace is streamed at most this many snapshots a second of wall time.
TRACE_STREAM_HZ = 20.0
LOOPBACK_NAMES = {"localhost", "localhost.localdomain", "ip6-localhost"}
SECURITY_HEADERS = {
    "Cache-Control": "no-store",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "X-Frame-Options": "DENY",
    "Content-Security-Policy": "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
    "connect-src 'self'; img-src 'self' data:; frame-ancestors 'none'",
}


class Source(Protocol):
    """What the server shows: a live :class:`Hub` or a :class:`Recording`."""

    mode: str
    mission_bytes: bytes


def parse_address(text: str) -> tuple[str, int]:
    """``[HOST:]PORT`` (IPv6 as ``[::1]:PORT``) -> (host, port); the host defaults to 127.0.0.1."""
    host, sep, port_text = text.rpartition(":")
    if not sep:
        host, port_text = "127.0.0.1", text
    host = host.strip("[]") or "127.0.0.1"
    if not port_text.isdigit() or not 0 <= int(port_text) <= 65535:
        raise UsageError(f"--serve {text}: give [HOST:]PORT with PORT a number from 0 to 65535 (0: any free port)")
    return host, int(port_text)


def is_loopback(host: str) -> bool:
    """True for 127.0.0.0/8, ::1 and localhost: only this machine can connect."""
    if host.lower() in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _host_of(header: str) -> str:
    """The host name of a Host header (no port, no IPv6 brackets)."""
    if header.startswith("["):
        return header[1 : header.find("]")] if "]" in header else header
    return header.rsplit(":", 1)[0] if header.count(":") == 1 else header


def page_bytes() -> bytes:
    """The page with its styles and scripts inlined: one request, nothing fetched from elsewhere."""
    static = resources.files("btnav.tools.view") / "static"
    html = (static / "index.html").read_text(encoding="utf-8")
    styles = "\n".join((static / name).read_text(encoding="utf-8") for name in STYLES)
    scripts = "\n".join(
        f"<script>\n{(static / name).read_text(encoding='utf-8')}\n//# sourceURL={name}\n</script>" for name in SCRIPTS
    )
    return html.replace("<!--STYLES-->", f"<style>\n{styles}\n</style>").replace("<!--SCRIPTS-->", scripts).encode()


def schema_bytes() -> bytes:
    return (resources.files("btnav.tools.view") / "snapshot.schema.json").read_bytes()


class ViewServer(ThreadingHTTPServer):
    """Serves one source on one address from a daemon thread; :meth:`close` stops it."""

    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, source: Source, host: str = "127.0.0.1", port: int = 0, token: str | None = None) -> None:
        self.source = source
        self.loopback = is_loopback(host)
        self.token = token if token is not None else (None if self.loopback else secrets.token_urlsafe(18))
        self.hostname = socket.gethostname().lower()  # this machine's own name is no rebinding
        self.page = page_bytes()
        self.schema = schema_bytes()
        self.streams = 0
        self._streams_lock = threading.Lock()
        self.closing = threading.Event()
        if ":" in host:
            self.address_family = socket.AF_INET6
        try:
            super().__init__((host, port), Handler)
        except OSError as exc:
            raise UsageError(f"--serve {host}:{port}: cannot listen there: {exc.strerror or exc}") from None
        self.host, self.port = host, self.server_address[1]
        self._thread = threading.Thread(
            target=lambda: self.serve_forever(poll_interval=0.1), name="btnav-view", daemon=True
        )  # close() then returns within a tenth of a second

    @property
    def url(self) -> str:
        """The page's address, with the token when one is needed."""
        host = socket.gethostname() if self.host in ("0.0.0.0", "::") else self.host
        host = f"[{host}]" if ":" in host else host
        query = f"?token={self.token}" if self.token else ""
        return f"http://{host}:{self.port}/{query}"

    def start(self) -> ViewServer:
        self._thread.start()
        return self

    def announce(self, out: Any = None) -> None:
        """Print the page's address (and why a token is in it) on stderr."""
        out = out or sys.stderr
        why = f" (bound to {self.host}: every request needs this token)" if self.token else ""
        out.write(f"btnav: view at {self.url}{why}\n")
        out.flush()

    def stream_opened(self) -> bool:
        with self._streams_lock:
            if self.streams >= MAX_STREAMS:
                return False
            self.streams += 1
            return True

    def stream_closed(self) -> None:
        with self._streams_lock:
            self.streams -= 1

    def drain(self, timeout_s: float = 2.0) -> None:
        """Give open streams up to ``timeout_s`` to send the final snapshot before the server closes."""
        deadline = time.monotonic() + timeout_s
        while self.streams and time.monotonic() < deadline:
            time.sleep(0.02)

    def close(self) -> None:
        self.closing.set()
        if self._thread.is_alive():
            self.shutdown()
        self.server_close()


class Handler(BaseHTTPRequestHandler):
    """One request: check who asks, then one entry of the route table."""

    server: ViewServer
    server_version = "btnav-view"

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - the stdlib's name
        """Quiet: the terminal belongs to the run's report."""

    # --- checks ------------------------------------------------------------------------------------

    def _query(self) -> dict[str, str]:
        return {k: v[-1] for k, v in parse_qs(urlsplit(self.path).query).items()}

    def _allowed(self) -> bool:
        srv = self.server
        if srv.token is None:
            host = _host_of(self.headers.get("Host", ""))
            if not (is_loopback(host) or host.lower() == srv.hostname):
                self._json(HTTPStatus.FORBIDDEN, {"error": f"Host {host!r} is not this machine's loopback name"})
                return False
            return True
        given = self._query().get("token", "")
        auth = self.headers.get("Authorization", "")
        if auth.startswith("Bearer "):
            given = auth[len("Bearer ") :].strip()
        if hmac.compare_digest(given.encode(), srv.token.encode()):
            return True
        self._json(
            HTTPStatus.UNAUTHORIZED,
            {"error": "this view needs the token printed at start: ?token=... or Authorization: Bearer ..."},
            {"WWW-Authenticate": 'Bearer realm="btnav"'},
        )
        return False

    # --- responses ---------------------------------------------------------------------------------

    def _send(self, status: int, body: bytes, content_type: str, extra: dict[str, str] | None = None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        for name, value in {**SECURITY_HEADERS, **(extra or {})}.items():
            self.send_header(name, value)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, doc: Any, extra: dict[str, str] | None = None) -> None:
        self._send(status, encode(doc), "application/json", extra)

    def _bytes(self, body: bytes) -> None:
        self._send(HTTPStatus.OK, body, "application/json")

    # --- routing -----------------------------------------------------------------------------------

    GETS = {
        "/": "page",
        "/index.html": "page",
        "/api/mission": "mission",
        "/api/snapshot": "snapshot",
        "/api/stream": "stream",
        "/api/timeline": "timeline",
        "/api/schema": "schema",
    }
    POSTS = {"/api/stop": "stop"}

    def _route(self, table: dict[str, str], other: dict[str, str], method: str) -> None:
        if not self._allowed():
            return
        route = urlsplit(self.path).path
        name = table.get(route)
        if name is None:
            if route in other:
                allow = "POST" if route in self.POSTS else "GET, HEAD"
                self._json(
                    HTTPStatus.METHOD_NOT_ALLOWED, {"error": f"{route} takes {allow}, not {method}"}, {"Allow": allow}
                )
            else:
                self._json(HTTPStatus.NOT_FOUND, {"error": f"no such page: {route}"})
            return
        with contextlib.suppress(BrokenPipeError, ConnectionResetError):  # the viewer went away
            getattr(self, f"_{name}")()

    def do_GET(self) -> None:  # noqa: N802 - the stdlib's name
        self._route(self.GETS, self.POSTS, "GET")

    def do_HEAD(self) -> None:  # noqa: N802
        self._route(self.GETS, self.POSTS, "HEAD")

    def do_POST(self) -> None:  # noqa: N802
        self._route(self.POSTS, self.GETS, "POST")

    def _not_allowed_here(self, method: str) -> None:
        if self._allowed():
            self._json(
                HTTPStatus.METHOD_NOT_ALLOWED, {"error": f"{method} is not used here"}, {"Allow": "GET, HEAD, POST"}
            )

    def do_PUT(self) -> None:  # noqa: N802
        self._not_allowed_here("PUT")

    def do_DELETE(self) -> None:  # noqa: N802
        self._not_allowed_here("DELETE")

    # --- endpoints ---------------------------------------------------------------------------------

    def _page(self) -> None:
        self._send(HTTPStatus.OK, self.server.page, "text/html; charset=utf-8")

    def _mission(self) -> None:
        self._bytes(self.server.source.mission_bytes)

    def _schema(self) -> None:
        self._send(HTTPStatus.OK, self.server.schema, "application/schema+json")

    def _tick_index(self, source: Recording) -> int | None:
        """The index of ``?tick=N`` in a recording (the last tick without it); None after a 400."""
        text = self._query().get("tick")
        if text is None:
            return source.ticks - 1
        try:
            return source.index_of(int(text))
        except ValueError:
            self._json(HTTPStatus.BAD_REQUEST, {"error": f"tick={text!r}: give a tick number"})
            return None

    def _snapshot(self) -> None:
        source = self.server.source
        if isinstance(source, Hub):
            if "tick" in self._query():
                self._json(HTTPStatus.BAD_REQUEST, {"error": "tick= is for a recorded trace (btnav view)"})
                return
            seq, cap = source.wait_newer(source.wait_newer(-1, 0)[0], 0.5)  # a fresh one if the loop runs
            if cap is None:
                seq, cap = source.wait_newer(0, FIRST_TICK_S)
            if cap is None:
                self._json(
                    HTTPStatus.SERVICE_UNAVAILABLE, {"error": "the run has not ticked yet"}, {"Retry-After": "1"}
                )
            else:
                self._bytes(source.snapshot_bytes(seq, cap))
            return
        assert isinstance(source, Recording)
        index = self._tick_index(source)
        if index is not None:
            self._bytes(source.snapshot_bytes(index))

    def _timeline(self) -> None:
        source = self.server.source
        if not isinstance(source, Recording):
            self._json(HTTPStatus.NOT_FOUND, {"error": "a live run has no timeline yet; btnav view TRACE has one"})
            return
        self._bytes(source.timeline_bytes)

    def _stop(self) -> None:
        origin = self.headers.get("Origin")
        if origin is not None and _host_of(urlsplit(origin).netloc) != _host_of(self.headers.get("Host", "")):
            self._json(HTTPStatus.FORBIDDEN, {"error": f"a stop from another origin ({origin}) is refused"})
            return
        source = self.server.source
        if not isinstance(source, Hub):
            self._json(HTTPStatus.CONFLICT, {"error": "nothing to stop: this is a recorded trace"})
        elif source.request_stop():
            self._json(HTTPStatus.ACCEPTED, {"stopping": True, "reason": "stopped from the viewer"})
        else:
            self._json(HTTPStatus.CONFLICT, {"error": "the run has already ended"})

    def _stream(self) -> None:
        srv = self.server
        if not srv.stream_opened():
            self._json(HTTPStatus.SERVICE_UNAVAILABLE, {"error": f"at most {MAX_STREAMS} streams at once"})
            return
        try:
            self.send_response(HTTPStatus.OK)
            self.send_header("Content-Type", "text/event-stream")
            for name, value in SECURITY_HEADERS.items():
                self.send_header(name, value)
            self.end_headers()
            self.wfile.write(b"retry: 2000\n\n")
            if isinstance(srv.source, Hub):
                self._stream_live(srv.source)
            else:
                self._stream_trace(srv.source)  # type: ignore[arg-type]
        finally:
            srv.stream_closed()

    def _event(self, seq: int, body: bytes) -> None:
        self.wfile.write(b"id: %d\ndata: %s\n\n" % (seq, body))
        self.wfile.flush()

    def _stream_live(self, hub: Hub) -> None:
        seq = -1
        while not self.server.closing.is_set():
            newest, cap = hub.wait_newer(seq, KEEPALIVE_S)
            if newest == seq or cap is None:
                if hub.ended:
                    return
                self.wfile.write(b": still here\n\n")
                self.wfile.flush()
                continue
            seq = newest
            self._event(seq, hub.snapshot_bytes(seq, cap))
            if cap.end is not None or hub.ended:
                return

    def _stream_trace(self, rec: Recording) -> None:
        """From ``?tick=`` on at ``?speed=`` times the recorded pace (default 1), at most 20 a second."""
        start = self._tick_index(rec)
        query = self._query()
        if "tick" not in query:
            start = 0
        try:
            speed = float(query.get("speed", "1"))
        except ValueError:
            speed = math.nan
        if start is None or not 0 < speed < 1e6:
            return
        hz = float(rec.hz)
        every = max(1, math.ceil(speed * hz / TRACE_STREAM_HZ))
        period_s = every / (hz * speed)
        due = time.monotonic()
        for index in range(start, rec.ticks, every):
            if self.server.closing.is_set():
                return
            self._event(index, rec.snapshot_bytes(index))
            due += period_s
            time.sleep(max(0.0, due - time.monotonic()))
        if (rec.ticks - 1 - start) % every:
            self._event(rec.ticks - 1, rec.snapshot_bytes(rec.ticks - 1))
