"""Every hostile file (FIFOs, devices, huge lists, alias bombs, files outside the mission's folder) is refused
in one line with exit 2, in a fresh process under a memory cap and a timeout: never obeyed, never a hang."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.formats.hostile import CASES, MEMORY_CAP_MB, Hostile, probe


@pytest.mark.parametrize(
    "case", [pytest.param(c, id=c.name, marks=[pytest.mark.slow] if c.slow else []) for c in CASES]
)
def test_hostile_input_is_refused_in_one_line(tmp_path: Path, case: Hostile):
    """btnav exits with the expected code and (for a refusal) one line naming what is wrong, within the
    memory cap, and does not hang (killed after 60 s)."""
    case.build(tmp_path)
    result = probe(case, tmp_path)
    assert not result.timed_out, f"{case.name}: btnav hung (killed after the timeout)"
    assert result.rc == case.rc, f"{case.name}: exit {result.rc}, under {MEMORY_CAP_MB} MB: {result.stderr[-600:]}"
    if case.rc == 2:
        assert len(result.stderr.splitlines()) == 1, result.stderr
        assert case.words in result.stderr, result.stderr
