"""Localise and Relocalise on the simulator: a robot carried off while it stands notices, or says it is lost."""

from __future__ import annotations

from pathlib import Path

import pytest

from btnav.drivers.sim import build_sim_drivers
from btnav.formats.mission import load_mission
from btnav.formats.scenario import load_scenario
from btnav.runner.loop import Runner
from tests.helpers import MISSIONS


def kidnapped(tmp_path: Path, profile: str, at_s: float, cell: tuple[int, int], seed: int):  # type: ignore[no-untyped-def]
    """The paper's mission on ``profile`` with the robot carried to ``cell`` once it stands still after ``at_s``."""
    mission = load_mission(MISSIONS / "paper.yaml")
    path = tmp_path / "kidnap.yaml"
    profile_text = (MISSIONS / "scenarios" / f"{profile}.yaml").read_text()
    path.write_text(profile_text + f"\nfaults:\n  - {{kind: kidnap, at_s: {at_s}, cell: [{cell[0]}, {cell[1]}]}}\n")
    drivers = build_sim_drivers(mission, load_scenario(path, mission), seed=seed)
    try:
        return Runner(mission, drivers).run()
    finally:
        drivers.close()


def test_a_robot_carried_one_cell_notices_and_recovers(tmp_path):
    """Carried from (7, 7) to (7, 6) while it stands: it finds itself again (the trace shows "the map stopped
    fitting", then a sweep) and truly succeeds."""
    result = kidnapped(tmp_path, "ideal", 17.0, (7, 6), seed=2)
    assert result.status == "success" and result.truth is not None and result.collisions == 0
    assert len(result.truth["visited"]) == len(result.visited)


@pytest.mark.parametrize(
    ("profile", "at_s", "cell", "seed"),
    [
        ("ideal", 6.0, (8, 4), 1),
        ("ideal", 28.0, (0, 6), 3),
        ("paper-robot", 6.0, (8, 4), 1),
        ("paper-robot", 28.0, (0, 6), 3),
    ],
)
def test_a_kidnapped_robot_never_claims_what_it_did_not_visit(tmp_path, profile, at_s, cell, seed):
    """Whatever a kidnap does, the run truly succeeds or fails with a reason; it never believes a visit the
    simulator did not see, and never collides."""
    result = kidnapped(tmp_path, profile, at_s, cell, seed)
    assert result.truth is not None and result.collisions == 0
    assert result.truth["visited"] == result.visited
    assert result.status == "success" or result.reason
