"""The view's HTTP server: the page (self-contained), the JSON endpoints, the stream, Stop by POST only,
the token on any address but loopback, and no request ever naming a file."""

from __future__ import annotations

import re
import socket
import threading
from collections.abc import Iterator

import jsonschema
import pytest

from btnav.drivers.clock import PacedClock
from btnav.drivers.sim import build_sim_drivers
from btnav.errors import UsageError
from btnav.formats.mission import load_mission
from btnav.runner.loop import Runner
from btnav.tools.view.hub import Hub
from btnav.tools.view.recording import Recording
from btnav.tools.view.server import ViewServer, is_loopback, parse_address
from tests.helpers import MISSIONS
from tests.tools.viewing import SCHEMA, mission_trace, poll, request, sse_events


@pytest.fixture
def live() -> Iterator[tuple[ViewServer, Hub]]:
    """A paper mission running at 4x real time in a thread, its hub served on 127.0.0.1."""
    mission = load_mission(MISSIONS / "paper.yaml")
    drivers = build_sim_drivers(mission, seed=0)
    drivers.clock = PacedClock(drivers.clock, 4.0)
    hub = Hub(mission)
    done = threading.Event()

    def should_stop() -> str | None:
        return "stopped from the viewer" if hub.stop_requested else ("test over" if done.is_set() else None)

    runner = Runner(mission, drivers, on_tick=hub.on_tick, should_stop=should_stop)
    thread = threading.Thread(target=lambda: hub.finish(runner.run().as_json()), daemon=True)
    server = ViewServer(hub).start()
    thread.start()
    yield server, hub
    done.set()
    thread.join(30)
    server.close()


def idle_hub() -> Hub:
    """A hub whose run has not started."""
    return Hub(load_mission(MISSIONS / "paper.yaml"))


def url(server: ViewServer, path: str) -> str:
    return f"http://127.0.0.1:{server.port}{path}"


def test_the_page_is_self_contained(live):
    """GET / is one HTML page with its scripts and styles inside: nothing to fetch from anywhere."""
    server, _ = live
    reply = request(url(server, "/"))
    assert reply.status == 200 and reply.headers["Content-Type"].startswith("text/html")
    page = reply.body.decode()
    assert '<canvas id="map"' in page and "BT.MapView" in page and "--running" in page
    assert not re.search(r"""(src|href)=["'](https?:)?//""", page), "an external resource"
    assert "connect-src 'self'" in reply.headers["Content-Security-Policy"]


def test_snapshot_is_valid_and_moves(live):
    """GET /api/snapshot passes the schema, and a later one is of a later tick."""
    server, _ = live
    first = request(url(server, "/api/snapshot")).json()
    jsonschema.validate(first, SCHEMA)
    later = poll(lambda: (s := request(url(server, "/api/snapshot")).json())["tick"] > first["tick"] and s)
    assert later["mission"] == "paper-figure"


def test_mission_document(live):
    """GET /api/mission has the map and says the run is live."""
    server, _ = live
    doc = request(url(server, "/api/mission")).json()
    assert doc["mode"] == "live" and doc["rows"] == 10 and doc["keypoints"]["home"] == [9, 0]


def test_stream_delivers_successive_snapshots(live):
    """GET /api/stream sends snapshots as Server-Sent Events, each newer than the one before."""
    server, _ = live
    events = sse_events(url(server, "/api/stream"), 5)
    assert len(events) == 5
    ticks = [e["tick"] for e in events]
    assert ticks == sorted(ticks) and len(set(ticks)) == 5
    seqs = [e["seq"] for e in events]
    assert len(set(seqs)) == 5


def test_three_viewers_share_the_captures(live):
    """Three streams at once each get snapshots; the loop captures once for all of them."""
    server, hub = live
    results: list[list[dict]] = [[], [], []]
    threads = [
        threading.Thread(target=lambda k=k: results[k].extend(sse_events(url(server, "/api/stream"), 6)))
        for k in range(3)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert all(len(r) == 6 for r in results)
    assert hub.captures < sum(len(r) for r in results)


def test_stop_is_a_post(live):
    """GET /api/stop is 405 (Allow: POST) and stops nothing; POST stops the run; the stream then ends
    with the run's end: interrupted, "stopped from the viewer"."""
    server, hub = live
    got = request(url(server, "/api/stop"))
    assert got.status == 405 and got.headers["Allow"] == "POST" and not hub.stop_requested
    posted = request(url(server, "/api/stop"), "POST")
    assert posted.status == 202 and posted.json()["reason"] == "stopped from the viewer" and hub.stop_requested
    last = sse_events(url(server, "/api/stream"), 10**6)[-1]
    jsonschema.validate(last, SCHEMA)
    assert last["status"] == "interrupted" and last["reason"] == "stopped from the viewer"
    assert last["report"]["exit_code"] == 130 and last["command"] == "stop"
    assert request(url(server, "/api/stop"), "POST").status == 409  # nothing left to stop


def test_stop_from_another_origin_is_refused(live):
    """A POST that a page of another site makes (its Origin says so) stops nothing."""
    server, hub = live
    reply = request(url(server, "/api/stop"), "POST", {"Origin": "http://evil.example"})
    assert reply.status == 403 and not hub.stop_requested


def test_loopback_answers_only_loopback_names(live):
    """Bound to 127.0.0.1, a request for another host name (DNS rebinding) is refused."""
    server, _ = live
    assert request(url(server, "/api/snapshot"), headers={"Host": "evil.example"}).status == 403
    assert request(url(server, "/api/snapshot"), headers={"Host": f"localhost:{server.port}"}).status == 200
    assert request(url(server, "/api/mission"), headers={"Host": f"{socket.gethostname()}:{server.port}"}).status == 200


@pytest.mark.parametrize("path", ["/../../etc/passwd", "/static/../snapshot.py", "/api/snapshot/../../x", "/app.js"])
def test_no_request_names_a_file(live, path):
    """Paths outside the fixed table are 404, whatever they say."""
    server, _ = live
    assert request(url(server, path)).status == 404


def test_a_tick_is_only_for_traces(live):
    """?tick= on a live run is a 400 that says why; a live run has no timeline."""
    server, _ = live
    reply = request(url(server, "/api/snapshot?tick=3"))
    assert reply.status == 400 and "trace" in reply.json()["error"]
    assert request(url(server, "/api/timeline")).status == 404


def test_any_other_address_needs_the_token():
    """Bound to 0.0.0.0, every request needs the token (query or bearer header): 401 without, even for the page."""
    server = ViewServer(idle_hub(), "0.0.0.0", 0).start()
    try:
        assert server.token and len(server.token) >= 20 and f"?token={server.token}" in server.url
        base = f"http://127.0.0.1:{server.port}"
        for path in ("/", "/api/snapshot", "/api/mission", "/api/stream", "/api/schema", "/nowhere"):
            reply = request(base + path)
            assert reply.status == 401 and reply.headers["WWW-Authenticate"].startswith("Bearer"), path
        assert request(base + "/api/stop", "POST").status == 401
        assert request(base + "/api/snapshot?token=wrong").status == 401
        assert request(base + f"/api/mission?token={server.token}").status == 200
        assert request(base + "/api/mission", headers={"Authorization": f"Bearer {server.token}"}).status == 200
        assert request(base + "/", headers={"Authorization": f"Bearer {server.token}x"}).status == 401
    finally:
        server.close()


def test_loopback_needs_no_token():
    """On 127.0.0.1 (only this machine can connect) there is no token."""
    server = ViewServer(idle_hub())
    try:
        assert server.token is None and server.url == f"http://127.0.0.1:{server.port}/"
    finally:
        server.close()


@pytest.mark.parametrize(
    ("text", "want"),
    [
        ("8080", ("127.0.0.1", 8080)),
        ("0", ("127.0.0.1", 0)),
        ("0.0.0.0:9000", ("0.0.0.0", 9000)),
        ("localhost:80", ("localhost", 80)),
        ("[::1]:8080", ("::1", 8080)),
        (":7000", ("127.0.0.1", 7000)),
    ],
)
def test_parse_address(text, want):
    """[HOST:]PORT, the host 127.0.0.1 unless given."""
    assert parse_address(text) == want


@pytest.mark.parametrize("text", ["http", "host:", "1:2:x", "99999", "-1"])
def test_bad_address_is_a_usage_error(text):
    """A port that is not 0-65535 is one line saying what is expected."""
    with pytest.raises(UsageError, match=r"\[HOST:\]PORT"):
        parse_address(text)


@pytest.mark.parametrize(
    ("host", "loopback"),
    [
        ("127.0.0.1", True),
        ("127.3.2.1", True),
        ("::1", True),
        ("localhost", True),
        ("0.0.0.0", False),
        ("192.168.1.5", False),
        ("::", False),
        ("robot.local", False),
    ],
)
def test_is_loopback(host, loopback):
    """Only loopback addresses and localhost count as this machine alone."""
    assert is_loopback(host) is loopback


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Recording:
    return Recording(str(mission_trace(tmp_path_factory.mktemp("trace"))))


def test_trace_snapshot_at_any_tick(recording):
    """A recorded trace serves the snapshot of the tick asked for, its timeline, and nothing to stop."""
    server = ViewServer(recording).start()
    try:
        for tick in (1, 37, recording.ticks):
            snap = request(url(server, f"/api/snapshot?tick={tick}")).json()
            jsonschema.validate(snap, SCHEMA)
            assert snap["tick"] == tick
        assert request(url(server, "/api/snapshot?tick=x")).status == 400
        assert request(url(server, "/api/timeline")).json()["ticks"] == recording.ticks
        assert request(url(server, "/api/mission")).json()["mode"] == "trace"
        assert request(url(server, "/api/stop"), "POST").status == 409
    finally:
        server.close()


def test_trace_stream_plays_from_a_tick(recording):
    """GET /api/stream?tick=N&speed=X plays the trace from tick N on, to its end."""
    server = ViewServer(recording).start()
    try:
        events = sse_events(url(server, f"/api/stream?tick={recording.ticks - 30}&speed=100"), 10**6)
        ticks = [e["tick"] for e in events]
        assert ticks[0] == recording.ticks - 30 and ticks[-1] == recording.ticks and ticks == sorted(ticks)
        assert events[-1]["status"] is not None
    finally:
        server.close()


def test_before_the_first_tick_the_snapshot_is_503(monkeypatch):
    """Until the run has ticked there is no snapshot: 503 with Retry-After, and the stream waits."""
    from btnav.tools.view import server as server_module

    monkeypatch.setattr(server_module, "FIRST_TICK_S", 0.0)
    server = ViewServer(idle_hub()).start()
    try:
        reply = request(url(server, "/api/snapshot"))
        assert reply.status == 503 and reply.headers["Retry-After"] == "1"
    finally:
        server.close()
