"""What the view's tests share: HTTP helpers, polling with a deadline, a served run in a subprocess,
a recorded trace."""

from __future__ import annotations

import json
import select
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import pytest

from tests.helpers import REPO

T = TypeVar("T")
SCHEMA = json.loads((REPO / "btnav" / "tools" / "view" / "snapshot.schema.json").read_text())


def poll(
    fn: Callable[[], T | None],
    deadline_s: float = 30.0,
    what: str = "the condition",
    explain: Callable[[], str] | None = None,
) -> T:
    """Call ``fn`` until it returns something truthy, or fail after ``deadline_s`` (never a fixed sleep),
    saying what ``explain`` finds then."""
    end = time.monotonic() + deadline_s
    while True:
        value = fn()
        if value:
            return value
        if time.monotonic() > end:
            pytest.fail(f"{what} did not happen within {deadline_s:g} s" + (f"; {explain()}" if explain else ""))
        time.sleep(0.02)


@dataclass
class Reply:
    status: int
    headers: dict[str, str]
    body: bytes

    def json(self) -> Any:
        return json.loads(self.body)


def request(url: str, method: str = "GET", headers: dict[str, str] | None = None, timeout_s: float = 10) -> Reply:
    """One HTTP request; error statuses are replies too."""
    req = urllib.request.Request(url, method=method, headers=headers or {}, data=b"" if method == "POST" else None)
    try:
        with urllib.request.urlopen(req, timeout=timeout_s) as res:
            return Reply(res.status, dict(res.headers), res.read())
    except urllib.error.HTTPError as err:
        return Reply(err.code, dict(err.headers), err.read())


def sse_events(url: str, count: int, timeout_s: float = 30) -> list[dict[str, Any]]:
    """The first ``count`` snapshots a Server-Sent Events stream delivers (fewer if it closes first)."""
    events = []
    with urllib.request.urlopen(url, timeout=timeout_s) as res:
        assert res.headers["Content-Type"] == "text/event-stream"
        for raw in res:
            line = raw.decode().rstrip("\n")
            if line.startswith("data: "):
                events.append(json.loads(line[len("data: ") :]))
                if len(events) >= count:
                    break
    return events


@dataclass
class Served:
    """A ``btnav`` command serving the view in a subprocess, and the page's address it printed."""

    proc: subprocess.Popen[str]
    url: str  # http://host:port/ (with ?token=... when one is needed)
    stderr_lines: list[str]

    @property
    def base(self) -> str:
        return self.url.split("?")[0].rstrip("/")

    @property
    def token(self) -> str | None:
        return self.url.split("?token=")[1] if "?token=" in self.url else None

    def api(self, path: str) -> str:
        return self.base + path

    def finish(self, timeout_s: float = 30) -> tuple[int, str, str]:
        out, err = self.proc.communicate(timeout=timeout_s)
        return self.proc.returncode, out, "".join(self.stderr_lines) + err


def read_address(proc: subprocess.Popen[str], deadline_s: float = 60) -> tuple[str, list[str]]:
    assert proc.stderr is not None
    lines: list[str] = []
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        ready, _, _ = select.select([proc.stderr], [], [], 0.5)
        if not ready:
            continue
        line = proc.stderr.readline()
        if not line:
            break
        lines.append(line)
        if "btnav: view at " in line:
            return line.split("btnav: view at ")[1].split()[0], lines
    proc.kill()
    pytest.fail(f"no address printed; stderr: {''.join(lines)}")


def mission_trace(tmp_path: Path, mission: str = "missions/paper.yaml", *extra: str) -> Path:
    """A trace of a simulated run of ``mission``."""
    trace = tmp_path / "run.jsonl"
    done = subprocess.run(
        [sys.executable, "-m", "btnav", "run", mission, "--trace", str(trace), *extra], cwd=REPO, capture_output=True
    )
    assert done.returncode in (0, 1), done.stderr
    return trace
