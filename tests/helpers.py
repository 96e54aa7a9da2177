"""What the tests share (importable, unlike conftest.py): paths, the fuzz scale, a clock that interrupts,
running the CLI in a subprocess, and reading a trace back (the loader fuzzing lives in tests/formats/fuzzing.py)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
MISSIONS = REPO / "missions"
SHARED_DATA = REPO.parent / "shared" / "data"
#: ``make fuzz`` runs the hypothesis fuzz tests this many times larger (over 10,000 files each way).
FUZZ_SCALE = int(os.environ.get("BTNAV_FUZZ_SCALE", "1"))


def fuzz_examples(n: int) -> int:
    """How many hypothesis examples a fuzz test runs: ``n`` normally, ``n * BTNAV_FUZZ_SCALE`` in ``make fuzz``."""
    return n * FUZZ_SCALE


def btnav(
    *args: str, stdin: str | None = None, env: dict[str, str] | None = None, timeout: float = 120.0
) -> subprocess.CompletedProcess[str]:
    """``python -m btnav ARGS`` from the repository, its output captured; ``env`` adds to the environment."""
    return subprocess.run(
        [sys.executable, "-m", "btnav", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        input=stdin,
        env={**os.environ, **env} if env else None,
        timeout=timeout,
    )


def trace_records(path: str | Path, kind: str | None = None) -> list[dict[str, Any]]:
    """Every record of a trace after its header (only those of type ``kind`` when given), checked."""
    from btnav.formats.trace import TraceReader

    return [r for _, r in TraceReader(path).records() if kind is None or r["type"] == kind]


class InterruptingClock:
    """A clock that passes waits through to ``inner`` until the ``n``-th, which raises Ctrl-C."""

    def __init__(self, inner: Any, n: int) -> None:
        self.inner = inner
        self.n = n

    def now_s(self) -> float:
        return float(self.inner.now_s())

    def wait_until(self, t_s: float) -> None:
        self.n -= 1
        if self.n <= 0:
            raise KeyboardInterrupt
        self.inner.wait_until(t_s)
