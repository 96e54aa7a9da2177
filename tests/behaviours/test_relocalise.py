"""Relocalise at a leg's end, tick by tick: a belief the key point's cell cannot confirm fetches a fix from the
nearest cell that sees a wall along what it lacks, comes back on a leash, and fails by name when trips run out."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours import AtKeyPoint, Relocalise
from btnav.behaviours.localise import DETOURS
from btnav.formats.mission import Mission
from btnav.testing import make_mission, set_pose, tick

#: An open floor 7 x 10: the middle of row 3 sees no wall within two cells along either axis.
OPEN = ["." * 10] * 7


@pytest.fixture
def mission() -> Mission:
    return make_mission(OPEN, home=(3, 0), far=(3, 5))


def arrive(cell: tuple[int, int], sd_rc_cm: tuple[float, float], fix_cm: tuple[float, float]) -> None:
    """The robot at ``cell``'s centre, the leg's end, with that spread and driving since a fix."""
    bb.put(bb.LEG, [(cell[0], cell[1] - 1), cell])
    set_pose(float(cell[0]), float(cell[1]), 90.0, sd_rc_cm=sd_rc_cm)
    bb.put(bb.FIX_CM, fix_cm)


def sweep(reloc: Relocalise, cell: tuple[int, int], sd_rc_cm: tuple[float, float]) -> Status:
    """Tick ``reloc`` while it sweeps, the belief turning 40° a tick at ``cell`` with that spread; its status
    once it stops turning."""
    theta = 90.0
    for i in range(40):
        theta += 40.0
        set_pose(float(cell[0]), float(cell[1]), theta, sd_rc_cm=sd_rc_cm)
        status = tick(reloc, heading_deg=theta % 360.0, now_s=0.05 * (i + 1))
        if status != Status.RUNNING or bb.get(bb.MOTION).action == "stop":
            return status
    raise AssertionError("the sweep did not end")


def at_the_fixing_cell(mission: Mission, fix_cm: tuple[float, float]) -> Relocalise:
    """A Relocalise that set off from (3, 5) on a trip to fetch a fix and has reached (3, 8) with ``fix_cm``
    driven since a fix: it is sweeping there (RUNNING)."""
    reloc = Relocalise(mission)
    arrive((3, 5), (2.0, 16.0), (0.0, 0.0))
    tick(reloc)
    set_pose(3.0, 8.0, 90.0, sd_rc_cm=(2.0, 10.0))
    bb.put(bb.FIX_CM, fix_cm)
    assert tick(reloc, heading_deg=90.0) == Status.RUNNING
    return reloc


def test_unsure_where_nothing_is_in_reach_fetches_a_fix_and_comes_back_on_a_leash(mission):
    """At (3, 5), ± 16 cm along the columns: no sweep (nothing there to meet squarely); the leg becomes the way
    to (3, 8), two cells from the map's east edge; there, with a fresh fix, the way back, and a leash of the
    three cells back that lets the claim count the fix fetched."""
    reloc, at = Relocalise(mission), AtKeyPoint(mission, kp="far")
    arrive((3, 5), (2.0, 16.0), (0.0, 0.0))
    assert tick(at) == Status.FAILURE
    assert tick(reloc) == Status.SUCCESS and bb.get(bb.MOTION).action == "stop"
    assert bb.get(bb.LEG) == [(3, 5), (3, 6), (3, 7), (3, 8)]
    assert "fetching a fix at (3, 8), 3 cells away" in bb.get(bb.EVENTS)[-1][2]
    set_pose(3.0, 8.0, 90.0, sd_rc_cm=(2.0, 2.0))
    bb.put(bb.FIX_CM, (0.0, 0.0))
    assert tick(reloc) == Status.SUCCESS
    assert bb.get(bb.LEG) == [(3, 8), (3, 7), (3, 6), (3, 5)]
    assert bb.get(bb.FIX_LEASH) == ((3, 5), 3 * mission.cell_size_cm)
    set_pose(3.0, 5.0, 90.0, sd_rc_cm=(3.0, 6.0))
    bb.put(bb.FIX_CM, (200.0, 200.0))  # driven three cells since the fix: within the leash
    assert tick(at) == Status.SUCCESS
    bb.put(bb.FIX_CM, (300.0, 300.0))  # ... not this far
    assert tick(at) == Status.FAILURE


def test_a_second_trip_keeps_the_leash_of_the_first(mission):
    """Back at (3, 5) on the 180 cm leash of a first trip and still unsure, the robot fetches a fix again; the
    axis the first trip fixed is driven on the wheels alone out to (3, 8) and back as well, so the leash it
    comes back with is the first one plus both ways (180 + 180 + 180 cm), not the way back alone: else the
    claim would lose what the first trip fetched."""
    reloc = Relocalise(mission)
    bb.put(bb.FIX_LEASH, ((3, 5), 180.0))
    arrive((3, 5), (2.0, 16.0), (0.0, 0.0))
    assert tick(reloc) == Status.SUCCESS and bb.get(bb.LEG)[-1] == (3, 8)
    set_pose(3.0, 8.0, 90.0, sd_rc_cm=(2.0, 2.0))
    assert tick(reloc) == Status.SUCCESS and bb.get(bb.LEG)[-1] == (3, 5)
    assert bb.get(bb.FIX_LEASH) == ((3, 5), 180.0 + 6 * mission.cell_size_cm)


def test_at_the_fixing_cell_without_a_fresh_fix_it_sweeps_once_then_goes_back(mission):
    """Arrived where the fix is to be had but not yet facing the wall: one sweep (the motors turn), then the
    way back whatever the sweep found."""
    reloc = at_the_fixing_cell(mission, (math.inf, math.inf))  # what it met on the way contradicted the belief
    assert "fetching a fix at (3, 8)" in reloc.feedback_message
    assert sweep(reloc, (3, 8), (2.0, 10.0)) == Status.RUNNING  # a full turn done: stopped
    assert bb.get(bb.LEG)[-1] == (3, 8)
    assert tick(reloc) == Status.SUCCESS
    assert bb.get(bb.LEG)[-1] == (3, 5) and bb.get(bb.FIX_LEASH) is not None


def test_a_leash_ends_when_the_leg_leads_elsewhere(mission):
    """The leash is for the trip's key point only: once a new leg leads elsewhere it is gone."""
    reloc = Relocalise(mission)
    bb.put(bb.FIX_LEASH, ((3, 5), 180.0))
    arrive((3, 2), (2.0, 2.0), (0.0, 0.0))
    bb.put(bb.LEG, [(3, 2), (3, 1), (3, 0)])
    assert tick(reloc) == Status.SUCCESS and bb.get(bb.FIX_LEASH) is None


def test_trips_run_out_and_the_arrival_fails_by_name(mission):
    """A belief that stays unsure however often a fix is fetched: DETOURS trips, then two sweeps, then a named
    failure that counts them; the visit is never claimed."""
    reloc = Relocalise(mission)
    for _ in range(DETOURS):
        arrive((3, 5), (2.0, 16.0), (0.0, 0.0))
        assert tick(reloc) == Status.SUCCESS and bb.get(bb.LEG)[-1] != (3, 5)
        reloc.trip = None  # came back (the leg to the key point again) as unsure as before
    arrive((3, 5), (2.0, 16.0), (0.0, 0.0))
    for _ in range(2):  # the sweeps it then takes there do not help either
        assert tick(reloc, heading_deg=90.0) == Status.RUNNING
        assert sweep(reloc, (3, 5), (2.0, 16.0)) == Status.RUNNING
    assert tick(reloc) == Status.FAILURE
    assert bb.get(bb.FAULT).startswith("unsure at (3, 5)") and f"{DETOURS} trips for a fix" in bb.get(bb.FAULT)


def test_a_belief_wide_across_the_way_looks_for_walls_as_far_as_it_may_truly_be(mission):
    """Driving along row 3 of the open floor: ± 20 cm across sees nothing beside (rows 2 and 4 are free), ± 100 cm
    reaches the map's edge four rows away: too wide, stop and sweep."""
    reloc = Relocalise(mission)
    bb.put(bb.LEG, [(3, 5), (3, 6), (3, 7)])
    set_pose(3.0, 5.0, 90.0, sd_rc_cm=(20.0, 2.0))
    assert reloc.too_wide_across("right") is None
    set_pose(3.0, 5.0, 90.0, sd_rc_cm=(100.0, 2.0))
    assert reloc.too_wide_across("right") == pytest.approx(100.0)
    assert tick(reloc) == Status.RUNNING and "across the way right" in reloc.feedback_message


def test_the_trip_s_sweep_stops_once_the_fix_it_came_for_is_read(mission):
    """Sweeping at the fixing cell, a fresh fix on both axes mid-turn: the leg leads back to the key point at
    once, and the motors stop on the next tick (a sweep ends turning, so that what it allows is decided before
    the robot stands)."""
    reloc = at_the_fixing_cell(mission, (150.0, 150.0))
    set_pose(3.0, 8.0, 130.0, sd_rc_cm=(2.0, 3.0))
    assert tick(reloc, heading_deg=130.0, now_s=0.05) == Status.RUNNING and bb.get(bb.MOTION).action != "stop"
    bb.put(bb.FIX_CM, (0.0, 0.0))
    set_pose(3.0, 8.0, 170.0, sd_rc_cm=(2.0, 3.0))
    assert tick(reloc, heading_deg=170.0, now_s=0.1) == Status.RUNNING and bb.get(bb.MOTION) != bb.STOP
    assert bb.get(bb.LEG)[-1] == (3, 5) and bb.get(bb.FIX_LEASH) == ((3, 5), 3 * mission.cell_size_cm)
    assert tick(reloc, heading_deg=173.0, now_s=0.15) == Status.RUNNING and bb.get(bb.MOTION) == bb.STOP


def test_a_full_sweep_confirms_the_belief_a_tick_before_it_stops(mission):
    """A full turn at a key point where no wall is met squarely along the rows: the sweep confirms the belief
    on both axes while the motors still turn, so the claim (At far?) is made on the next tick, before the
    robot stands, and the stop comes with it. (Stopped first, a robot carried off as it stops would claim
    the key point from the cell it was put down in: nothing the sweep read could tell.)"""
    reloc, at = Relocalise(mission), AtKeyPoint(mission, kp="far")
    arrive((3, 5), (2.0, 2.0), (200.0, 200.0))
    assert tick(at) == Status.FAILURE
    assert tick(reloc, heading_deg=90.0) == Status.RUNNING and "relocalising" in reloc.feedback_message
    theta = 90.0
    while "swept a full turn" not in reloc.feedback_message:
        assert theta < 540.0, "the sweep did not end"
        theta += 40.0
        set_pose(3.0, 5.0, theta, sd_rc_cm=(2.0, 2.0))
        assert tick(reloc, heading_deg=theta % 360.0) == Status.RUNNING
    assert bb.get(bb.MOTION) != bb.STOP and bb.get(bb.FIX_CM) == (0.0, 0.0)  # past 360 degrees, still turning
    assert tick(at) == Status.SUCCESS  # claimed while still turning
    assert tick(reloc) == Status.RUNNING and bb.get(bb.MOTION) == bb.STOP


def lose(reloc: Relocalise, now_s: float) -> float | None:
    """The map stopped fitting a while ago at (3, 5): tick ``reloc`` once at ``now_s``; the spread it asked for."""
    arrive((3, 5), (2.0, 2.0), (0.0, 0.0))
    bb.put(bb.LOST_S, 2.0)
    assert tick(reloc, now_s=now_s) == Status.RUNNING
    spread = bb.get(bb.SPREAD_CELLS)
    bb.put(bb.SPREAD_CELLS, None)
    return spread


def test_lost_again_soon_spreads_the_belief_twice_as_far(mission):
    """A sweep that settled on a wrong place 1.5 cells around, then the map stops fitting again: the robot is
    further off than one cell, so the next spread reaches twice as far (3, 6 cells, no further); lost again
    only after a long while, 1.5 cells again."""
    reloc = Relocalise(mission)
    spreads = []
    for now_s in (10.0, 40.0, 70.0, 100.0, 300.0):
        reloc.turner, reloc.sweeps = None, 0  # each sweep ended, and found a place the map fitted
        spreads.append(lose(reloc, now_s))
    assert spreads == [1.5, 3.0, 6.0, 6.0, 1.5]


@pytest.mark.parametrize(("unfit", "status"), [(False, Status.SUCCESS), (True, Status.FAILURE)])
def test_after_the_sweeps_a_wide_belief_drives_on_a_misfit_fails(mission, unfit, status):
    """The sweeps spent: a belief the map fits but the sweeps could not narrow drives on (nothing within reach
    says more here); one whose last sweep began with the map not fitting ends the mission by name."""
    reloc = Relocalise(mission)
    lose(reloc, 10.0)  # the first sweep begins
    reloc.turner = None  # ... and the last of three ends
    reloc.unfit, reloc.sweeps = unfit, 3
    arrive((3, 5), (40.0, 40.0), (0.0, 0.0))
    bb.put(bb.LOST_S, 0.0)
    assert tick(reloc, now_s=40.0) == status
    if status == Status.FAILURE:
        assert bb.get(bb.FAULT).startswith("lost at (3, 5)")


def test_readings_that_leave_the_next_cell_open_where_no_wall_faces_fetch_a_fix_at_once(mission):
    """Sure by its spread and just confirmed, but the readings do not rule out the next cell along the columns
    (``/robot/edge_nats`` under 3): where no wall faces the cell along them a sweep would meet nothing, so
    the robot sets off for a fix at once, saying why; beside a wall that faces it along them, it sweeps."""
    reloc = Relocalise(mission)
    arrive((3, 5), (2.0, 2.0), (0.0, 0.0))
    bb.put(bb.EDGE_NATS, (40.0, 0.5))
    assert tick(reloc) == Status.SUCCESS and bb.get(bb.LEG)[-1] == (3, 8)
    assert "the readings do not rule out the next cell along the columns (0 nats)" in reloc.feedback_message
    reloc = Relocalise(mission)
    arrive((3, 8), (2.0, 2.0), (0.0, 0.0))  # the map's east edge a cell away faces it along the columns
    bb.put(bb.EDGE_NATS, (40.0, 0.5))
    assert tick(reloc, heading_deg=90.0) == Status.RUNNING and bb.get(bb.LEG)[-1] == (3, 8)  # a sweep begins
