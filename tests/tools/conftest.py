"""The view tests' fixture: a ``btnav`` command serving the page in a subprocess (helpers: viewing.py)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator

import pytest

from tests.helpers import REPO
from tests.tools.viewing import Served, read_address


@pytest.fixture
def serve() -> Iterator[Callable[..., Served]]:
    """Start ``btnav ARGS`` (which must serve), wait for its address; killed at the end if still running."""
    started: list[subprocess.Popen[str]] = []

    def start(*args: str) -> Served:
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        proc = subprocess.Popen(
            [sys.executable, "-m", "btnav", *args],
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        started.append(proc)
        url, lines = read_address(proc)
        return Served(proc, url, lines)

    yield start
    for proc in started:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
