"""Fixtures shared by the whole suite."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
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
