"""Fixtures shared by the whole suite."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: ``make fuzz`` runs the hypothesis fuzz tests this many times larger (over 10,000 files each way).
FUZZ_SCALE = int(os.environ.get("BTNAV_FUZZ_SCALE", "1"))


def fuzz_examples(n: int) -> int:
    """How many hypothesis examples a fuzz test runs: ``n`` normally, ``n * BTNAV_FUZZ_SCALE`` in ``make fuzz``."""
    return n * FUZZ_SCALE


MISSIONS = REPO / "missions"
SHARED_DATA = REPO.parent / "shared" / "data"


@pytest.fixture
def write_mission(tmp_path: Path):
    """Write YAML text to a file in a fresh folder and return its path."""

    def write(text: str, name: str = "mission.yaml") -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path

    return write


class InterruptingClock:
    """A clock that passes waits through to ``inner`` until the ``n``-th, which raises Ctrl-C."""

    def __init__(self, inner: object, n: int) -> None:
        self.inner = inner
        self.n = n

    def now_s(self) -> float:
        return self.inner.now_s()  # type: ignore[attr-defined, no-any-return]

    def wait_until(self, t_s: float) -> None:
        self.n -= 1
        if self.n <= 0:
            raise KeyboardInterrupt
        self.inner.wait_until(t_s)  # type: ignore[attr-defined]
