"""NoFault, AtKeyPoint and WatchSensors: the conditions that stop a branch, and the sensor watch at the head."""

from __future__ import annotations

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours import AtKeyPoint, NoFault, WatchSensors
from btnav.testing import set_pose, tick


def test_no_fault_passes_until_a_fault_and_then_says_it(mission):
    """NoFault is SUCCESS with no fault, FAILURE with the fault itself as its feedback."""
    guard = NoFault(mission)
    assert tick(guard) == Status.SUCCESS
    bb.put(bb.FAULT, "compass unreadable for 2.0 s at (0, 0)")
    assert tick(guard) == Status.FAILURE
    assert guard.feedback_message == "compass unreadable for 2.0 s at (0, 0)"


def test_a_range_that_stays_fixed_while_the_wheels_turn_is_a_stuck_sensor(mission):
    """The same reading to the hundredth while the wheels turn a cell's worth is a fault; it always succeeds."""
    watch = WatchSensors(mission)
    per_cell = mission.ticks_per_cell
    for k in range(12):
        assert tick(watch, range_cm=31.5, ticks=(int(k * per_cell / 5), int(k * per_cell / 5))) == Status.SUCCESS
    assert "ultrasonic stuck at 31.5 cm" in (bb.get(bb.FAULT) or "")


def test_a_fixed_range_while_standing_or_readings_that_change_are_fine(mission):
    """Standing still, or readings that move with the robot, or nothing in range: no fault."""
    watch = WatchSensors(mission)
    for k in range(50):
        tick(watch, range_cm=31.5, ticks=(0, 0), now_s=0.05 * k)
    for k in range(50):
        tick(watch, range_cm=90.0 - k, ticks=(10 * k, 10 * k))
    for k in range(50):
        tick(watch, range_cm=400.0, ticks=(10 * k, 10 * k))
    assert bb.get(bb.FAULT) is None


def test_at_key_point_needs_the_robot_surely_in_the_cell(mission):
    """Near the key point's centre and sure of it: SUCCESS; near its edge for the spread (taken as at least
    5 cm), unsure or lost: FAILURE."""
    at = AtKeyPoint(mission, kp="far")
    set_pose(0.0, 4.9, 90.0)
    assert tick(at) == Status.SUCCESS
    set_pose(0.0, 4.7, 90.0)  # 18 cm from the centre of (0, 5), half a cell is 30: sure with 2 cm (5 at least)
    assert tick(at) == Status.SUCCESS
    set_pose(0.0, 4.7, 90.0, sd_rc_cm=(2.0, 8.0))  # ... not with 8 cm along the columns
    assert tick(at) == Status.FAILURE and "not surely at far" in at.feedback_message
    set_pose(0.0, 4.6, 90.0, sd_cm=0.5)  # 24 cm from the centre: a belief sure of itself still keeps off the edge
    assert tick(at) == Status.FAILURE
    set_pose(0.0, 5.0, 90.0, sd_cm=16.0)
    assert tick(at) == Status.FAILURE
    set_pose(0.0, 5.0, 90.0)
    bb.put(bb.LOST_S, 0.5)  # the map has stopped fitting the readings
    assert tick(at) == Status.FAILURE


def test_a_claim_on_the_way_back_from_a_fix_keeps_more_spreads_inside_the_cell_along_the_old_fix(mission):
    """On the leash of a trip for a fix, an axis whose fix is older than 1.5 cells of driving was carried by
    the wheels alone: the belief must lie LEASH_SDS (2.5) spreads inside the cell along it, not 2. 12 cm off
    the centre with 6 cm of spread (7.8 with the 5 cm floor) is 27.6 cm of the 30 by 2 spreads, 31.5 by 2.5."""
    at = AtKeyPoint(mission, kp="far")
    set_pose(0.0, 4.8, 90.0, sd_rc_cm=(2.0, 6.0))
    bb.put(bb.FIX_LEASH, ((0, 5), 120.0))
    bb.put(bb.FIX_CM, (0.0, 50.0))
    assert tick(at) == Status.SUCCESS
    bb.put(bb.FIX_CM, (0.0, 150.0))  # the columns' fix is the trip's, 150 cm back: within the leash
    assert tick(at) == Status.FAILURE and "not surely at far" in at.feedback_message
    set_pose(0.0, 4.95, 90.0, sd_rc_cm=(2.0, 6.0))  # 3 cm off: 2.5 spreads fit
    assert tick(at) == Status.SUCCESS
    set_pose(0.2, 5.0, 90.0, sd_rc_cm=(6.0, 2.0))
    bb.put(bb.FIX_CM, (0.0, 150.0))  # the same spread along the rows, whose fix is fresh: 2 spreads do
    assert tick(at) == Status.SUCCESS


def test_at_key_point_needs_the_readings_to_rule_out_the_cell_next_door(mission):
    """Sure in the cell by its spread and fixes, but the readings fit the belief moved just past the cell's
    edge about as well (``/robot/edge_nats`` under 3 on an axis): FAILURE; with 3 nats or more on both
    axes, or nothing weighed (None), SUCCESS."""
    at = AtKeyPoint(mission, kp="far")
    set_pose(0.0, 4.9, 90.0)
    bb.put(bb.EDGE_NATS, (40.0, 1.0))
    assert tick(at) == Status.FAILURE and "not surely at far" in at.feedback_message
    bb.put(bb.EDGE_NATS, (-20.0, 40.0))  # the readings prefer the cell next door along the rows
    assert tick(at) == Status.FAILURE
    bb.put(bb.EDGE_NATS, (3.0, 40.0))
    assert tick(at) == Status.SUCCESS
    bb.put(bb.EDGE_NATS, None)
    assert tick(at) == Status.SUCCESS
