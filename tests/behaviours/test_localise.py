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
    """Carried from (7, 7) to (7, 6) as it stops there: it finds itself again (the trace shows "the map
    stopped fitting", then a sweep) and truly succeeds. (Carried on the very tick a sweep ends, when the claim
    is made on the readings before, it would claim c: no reading could have told it.)"""
    result = kidnapped(tmp_path, "ideal", 16.0, (7, 6), seed=2)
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


class FixedReading:
    """What the filter says about the reading it just used (the attributes Localise reads)."""

    def __init__(self, explained: float, width_cm: float, contradicted: bool = False) -> None:
        self.readings = 1
        self.nearest_last = 100.0
        self.explained_last = explained
        self.width_last = width_cm
        self.contradicted_last = contradicted


@pytest.mark.parametrize(
    ("reading", "explained", "width", "theta", "fix"),
    [
        (90.0, 0.9, 4.0, 0.0, (0.0, 80.0)),  # a wall met squarely a metre ahead: a fix of the rows
        (90.0, 0.9, 4.0, 200.0, (0.0, 80.0)),  # ... behind, 20 deg off the rows' axis: still the rows
        (90.0, 0.9, 4.0, 280.0, (120.0, 0.0)),  # ... to the left: a fix of the columns
        (90.0, 0.9, 4.0, 43.0, (120.0, 80.0)),  # ... half way between: the wall may be either axis's
        (330.0, 0.9, 4.0, 0.0, (120.0, 80.0)),  # 3.3 m ahead: the HC-SR04's error there is a large share of a cell
        (90.0, 0.9, 30.0, 0.0, (120.0, 80.0)),  # a cone grazing a wall fits almost anywhere
        (90.0, 0.2, 4.0, 0.0, (120.0, 80.0)),  # not what the map predicts
    ],
)
def test_only_a_near_wall_met_squarely_is_a_position_fix(reading, explained, width, theta, fix):
    """``/robot/fix_cm`` restarts on the axis the beam runs along (within FIX_AXIS_DEG of it) only for a
    reading the map explains, from a wall met squarely and near (FIX_RANGE_CM); the other axis keeps
    counting. A beam at 45 deg to the walls fixes neither: the wall it meets may be the side wall, which
    says nothing of how far along the robot is."""
    from btnav import blackboard as bb
    from btnav.behaviours import Localise
    from btnav.testing import make_mission

    mission = make_mission()
    bb.reset(mission)
    bb.put(bb.FIX_CM, (120.0, 80.0))
    Localise(mission)._ahead(FixedReading(explained, width), reading, theta)  # type: ignore[arg-type]
    assert bb.get(bb.FIX_CM) == fix


def test_lost_soon_after_a_spread_the_robot_stays_lost_until_the_next():
    """Lost for LOST_S within LOST_AGAIN_S of a relocalisation's spread, the robot stays lost though the map
    fits again (the belief may have settled on a wrong place that explains what it sees), until the next
    spread; lost long after a spread, it is lost only while the map misfits."""
    from btnav import blackboard as bb
    from btnav.behaviours import Localise
    from btnav.behaviours.localise import LOST_AGAIN_S, LOST_S
    from btnav.testing import make_mission, tick

    mission = make_mission()
    bb.reset(mission)
    loc = Localise(mission)
    tick(loc, now_s=0.0)
    bb.put(bb.SPREAD_CELLS, 1.5)
    tick(loc, now_s=1.0)
    assert loc.filter is not None and bb.get(bb.SPREAD_CELLS) is None

    def misfit(now_s: float, fit: float) -> None:
        assert loc.filter is not None
        loc.filter.w_fast, loc.filter.w_slow = fit, 1.0  # the fit: the readings' short average over the long
        loc.filter._cached = None
        tick(loc, now_s=now_s)

    for now_s, fit in ((10.0, 1e-6), (10.0 + LOST_S, 1e-6), (12.0, 1.0), (13.0, 1.0)):
        misfit(now_s, fit)
    assert bb.get(bb.LOST_S) == pytest.approx(3.0)  # lost since 10 s, the map fitting again from 12 s
    bb.put(bb.SPREAD_CELLS, 1.5)
    tick(loc, now_s=14.0)
    assert bb.get(bb.LOST_S) == 0.0
    later = 14.0 + LOST_AGAIN_S
    for now_s, fit in ((later, 1e-6), (later + LOST_S, 1e-6), (later + 2.0, 1.0)):
        misfit(now_s, fit)
    assert bb.get(bb.LOST_S) == 0.0


class FixedEdges:
    """The edge check's nats as a filter gives them: the whole driving a claim rests on, and the last fix's."""

    def __init__(self) -> None:
        self.windows: tuple[float, ...] = ()

    def edge_nats(self, row: int, col: int, margin: float, within_cm: float) -> tuple[float, float]:
        self.windows = (within_cm,)
        return (50.0, 50.0)

    def edge_nats_within(self, row: int, col: int, margin: float, windows_cm: tuple[float, ...]) -> list:
        self.windows = tuple(windows_cm)
        return [(50.0, 60.0), (-10.0, 0.0)]


def test_on_the_way_back_from_a_fix_the_last_readings_must_not_favour_the_cell_next_door():
    """Without a leash the edge check weighs the last 1.5 cells of driving. On the way back from a trip for a
    fix it weighs the whole way back, the trip's fix with it, but the readings of the last 1.5 cells may
    favour the cell next door by no more than CLAIM_NATS: -10 nats along the rows (the wheels slipped since
    the fix) sink the claim there; 0 (nothing seen along the columns) does not."""
    from btnav.behaviours import Localise
    from btnav.behaviours.base import CLAIM_NATS, fix_limit_cm
    from btnav.testing import make_mission

    mission = make_mission()
    loc, edges = Localise(mission), FixedEdges()
    assert loc._edge_nats(edges, (0, 5), 0.0) == (50.0, 50.0)  # type: ignore[arg-type]
    assert edges.windows == (fix_limit_cm(mission),)
    rows, cols = loc._edge_nats(edges, (0, 5), 120.0)  # type: ignore[arg-type]
    assert edges.windows == (fix_limit_cm(mission, 120.0), fix_limit_cm(mission))
    assert rows < CLAIM_NATS <= cols
