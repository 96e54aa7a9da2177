"""``btnav run --serve`` and ``btnav view`` as a user runs them: the address on stderr, a snapshot that
follows the robot, the stream, Stop ending the run with exit 130 and the motors stopped."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

from tests.helpers import REPO
from tests.tools.viewing import mission_trace, poll, request, sse_events


def test_run_serve_follows_the_robot_and_stops(serve, tmp_path):
    """The snapshot changes as the robot moves, the stream delivers, and Stop ends the run: exit 130,
    the reason in the report, the trace's last command 'stop'."""
    trace = tmp_path / "t.jsonl"
    run = serve("run", "missions/paper.yaml", "--serve", "127.0.0.1:0", "--speed", "4", "--trace", str(trace))
    assert run.url.startswith("http://127.0.0.1:") and run.token is None
    first = request(run.api("/api/snapshot")).json()
    moved = poll(
        lambda: (s := request(run.api("/api/snapshot")).json())["pose"] != first["pose"] and s, what="the robot moving"
    )
    assert moved["tick"] > first["tick"]
    events = sse_events(run.api("/api/stream"), 3)
    assert len(events) == 3 and events[0]["tick"] < events[-1]["tick"]
    assert request(run.api("/api/stop")).status == 405
    assert request(run.api("/api/stop"), "POST").status == 202
    code, out, err = run.finish()
    assert code == 130, err
    assert "stopped from the viewer" in out
    lines = trace.read_text().splitlines()
    assert json.loads(lines[-1])["cmd"] == "stop"


def test_run_serve_on_any_address_prints_a_token(serve):
    """Bound to 0.0.0.0 the address printed carries a token; without it every request is 401."""
    run = serve("run", "missions/paper.yaml", "--serve", "0.0.0.0:0", "--speed", "2")
    assert run.token and "every request needs" in "".join(run.stderr_lines)
    port = run.base.rsplit(":", 1)[1]
    base = f"http://127.0.0.1:{port}"
    assert request(base + "/api/snapshot").status == 401
    assert request(base + "/").status == 401
    assert request(base + "/api/stop", "POST").status == 401
    assert request(f"{base}/api/snapshot?token={run.token}").status == 200
    assert request(base + "/api/stop", "POST", {"Authorization": f"Bearer {run.token}"}).status == 202
    code, _, _ = run.finish()
    assert code == 130


def test_run_serve_to_the_end(serve):
    """A run that finishes by itself exits with its own code; the last snapshot has the report."""
    run = serve("run", "missions/paper.yaml", "--serve", "0", "--speed", "50")
    last = sse_events(run.api("/api/stream"), 10**6)[-1]
    assert last["status"] == "success" and last["report"]["visited"][-1] == "home"
    code, out, _ = run.finish()
    assert code == 0 and "paper-figure: success" in out


def test_view_serves_a_trace(serve, tmp_path):
    """btnav view TRACE serves any tick of the recording, and Ctrl-C ends it with exit 0."""
    trace = mission_trace(tmp_path)
    ticks = sum(1 for line in trace.read_text().splitlines() if '"type":"tick"' in line)
    view = serve("view", str(trace), "--serve", "127.0.0.1:0")
    timeline = request(view.api("/api/timeline")).json()
    assert timeline["ticks"] == ticks
    assert request(view.api("/api/snapshot?tick=100")).json()["tick"] == 100
    view.proc.send_signal(signal.SIGINT)
    code, _, _ = view.finish()
    assert code == 0


def test_a_bad_address_is_one_line():
    """--serve with no port number is a usage error: one line, exit 2."""
    done = subprocess.run(
        [sys.executable, "-m", "btnav", "run", "missions/paper.yaml", "--serve", "nowhere"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "[HOST:]PORT" in done.stderr
