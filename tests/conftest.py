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


MUTATION_CHARS = [*":-[]{},#.10 \n\t'\"!&*|>x9", "\x85", "\u2028", "é"]


def mutate(text: str, data) -> str:  # type: ignore[no-untyped-def]
    """``text`` with 1-4 characters deleted, replaced or inserted, a tail cut or a line doubled, drawn
    from a hypothesis ``data`` object: the fuzz tests' one mutation."""
    from hypothesis import strategies as st

    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, max(0, len(text) - 1)))
        op = data.draw(st.sampled_from(["delete", "replace", "insert", "cut", "dup-line"]))
        ch = data.draw(st.sampled_from(MUTATION_CHARS))
        if op == "delete":
            text = text[:i] + text[i + 1 :]
        elif op == "replace":
            text = text[:i] + ch + text[i + 1 :]
        elif op == "insert":
            text = text[:i] + ch + text[i:]
        elif op == "cut":
            text = text[:i]
        else:
            lines = text.split("\n")
            j = i % len(lines)
            text = "\n".join(lines[: j + 1] + lines[j:])
    return text
