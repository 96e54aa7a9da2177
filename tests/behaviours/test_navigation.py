"""PlanPath, AlignHeading, DriveOneCell: blackboard in, /cmd/motion out, tick by tick."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours import AlignHeading, DriveOneCell, PlanPath
from btnav.testing import make_mission, set_leg, tick


def motion() -> bb.Motion:
    return bb.get(bb.MOTION)


# --- PlanPath ---------------------------------------------------------------------------------------


def test_plan_path_writes_the_leg(mission):
    """PlanPath writes the A* leg from the robot's cell to the target, both ends included."""
    plan = PlanPath(mission, kp="far")
    assert tick(plan) == Status.SUCCESS
    assert bb.get(bb.LEG) == [(0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (0, 5)]
    assert bb.get(bb.REMAINING)[0] == "far"
    assert "5 cells" in plan.feedback_message


def test_plan_path_avoids_runtime_blocked_cells(mission):
    """An unexpired run-time blockage is routed around; an expired one is ignored."""
    bb.put(bb.BLOCKED, {(0, 2): 100.0})
    assert tick(PlanPath(mission, kp="far"), now_s=10.0) == Status.SUCCESS
    assert (0, 2) not in bb.get(bb.LEG) and len(bb.get(bb.LEG)) == 10
    assert tick(PlanPath(mission, kp="far"), now_s=150.0) == Status.SUCCESS
    assert len(bb.get(bb.LEG)) == 6


def test_plan_path_fails_naming_an_unreachable_target():
    """A target the static map cuts off fails, naming the target."""
    m = make_mission(["..#.", "..#."], home=(0, 0), shop=(0, 3))
    bb.reset(m)
    plan = PlanPath(m, kp="shop")
    assert tick(plan) == Status.FAILURE
    assert "shop" in plan.feedback_message


# --- AlignHeading -----------------------------------------------------------------------------------


def test_align_turns_the_shorter_way(mission):
    """At 10° with a target of 350° the shorter way is left (−20°), at turn_pwm."""
    set_leg((1, 0), (0, 0))  # a step forward: bearing 350
    align = AlignHeading(mission)
    assert tick(align, heading_deg=10.0) == Status.RUNNING
    assert motion() == bb.Motion("left", 0.3)
    assert tick(align, heading_deg=300.0) == Status.RUNNING
    assert motion().action == "right"


@pytest.mark.parametrize(
    ("heading", "status"),
    [(352.0, Status.SUCCESS), (348.0, Status.SUCCESS), (352.1, Status.RUNNING), (347.9, Status.RUNNING)],
)
def test_align_tolerance_edges(mission, heading, status):
    """Within ±2° (inclusive) of the bearing succeeds; just outside keeps turning."""
    set_leg((1, 0), (0, 0))
    assert tick(AlignHeading(mission), heading_deg=heading) == status


def test_align_success_stops_and_sets_facing(mission):
    """Aligned: the motors stop and /robot/facing is the step's direction."""
    set_leg((0, 0), (0, 1))  # right: bearing 80
    align = AlignHeading(mission)
    assert tick(align, heading_deg=81.5) == Status.SUCCESS
    assert motion() == bb.STOP and bb.get(bb.FACING) == "right"


def test_align_wraps_round_north(mission):
    """A target of 350° reached from 5° goes left across 0°; inside the band it stops, and succeeds
    when a fresh reading a moment later is still inside."""
    set_leg((1, 0), (0, 0))
    align = AlignHeading(mission)
    for k, heading in enumerate((5.0, 1.0, 357.0)):
        assert tick(align, heading_deg=heading, now_s=0.05 * k) == Status.RUNNING
        assert motion().action == "left"
    assert tick(align, heading_deg=351.0, now_s=0.15) == Status.RUNNING
    assert motion() == bb.STOP
    assert tick(align, heading_deg=351.0, now_s=0.3) == Status.SUCCESS


def test_align_turns_again_when_it_coasted_out_of_the_band(mission):
    """Stopped inside the band, a fresh reading outside it (the robot coasted on) turns again."""
    set_leg((1, 0), (0, 0))
    align = AlignHeading(mission)
    tick(align, heading_deg=10.0, now_s=0.0)
    assert tick(align, heading_deg=351.0, now_s=0.05) == Status.RUNNING and motion() == bb.STOP
    assert tick(align, heading_deg=346.0, now_s=0.2) == Status.RUNNING
    assert motion().action == "right"


def test_align_halves_pwm_after_an_overshoot_down_to_min_turn_pwm(mission):
    """Crossing the band (error changes sign) halves the turn PWM, but never below min_turn_pwm."""
    set_leg((0, 0), (0, 1))  # bearing 80
    align = AlignHeading(mission)
    tick(align, heading_deg=70.0)
    assert motion() == bb.Motion("right", 0.3)
    tick(align, heading_deg=90.0)
    assert motion() == bb.Motion("left", mission.behaviour.min_turn_pwm)


def test_align_waits_for_compass_then_fails(mission):
    """Heading None: stopped and RUNNING until compass_timeout_s, then FAILURE 'compass unreadable'."""
    set_leg((0, 0), (0, 1))
    align = AlignHeading(mission)
    assert tick(align, heading_deg=None, now_s=1.0) == Status.RUNNING
    assert motion() == bb.STOP
    assert tick(align, now_s=2.9) == Status.RUNNING
    assert tick(align, now_s=3.0) == Status.FAILURE
    assert "compass unreadable" in align.feedback_message
    assert "compass unreadable" in bb.get(bb.FAULT)


def test_align_compass_comes_back(mission):
    """A heading that returns before the timeout resumes the turn."""
    set_leg((0, 0), (0, 1))
    align = AlignHeading(mission)
    tick(align, heading_deg=None, now_s=1.0)
    assert tick(align, heading_deg=60.0, now_s=2.5) == Status.RUNNING
    assert motion().action == "right"


# --- DriveOneCell -----------------------------------------------------------------------------------


def test_drive_one_cell_with_uneven_wheels(mission):
    """Forward at forward_pwm until the mean of both wheels reaches ticks_per_cell; then the cell advances."""
    set_leg((0, 0), (0, 1))
    tpc = mission.ticks_per_cell  # 60 / 20.4 * 20 = 58.8
    drive = DriveOneCell(mission)
    assert tick(drive, ticks=(0, 0), range_cm=None) == Status.RUNNING
    assert motion() == bb.Motion("forward", 0.6)
    assert tick(drive, ticks=(50, 60)) == Status.RUNNING  # mean 55 < 58.8
    assert bb.get(bb.CELL) == (0, 0)
    assert tick(drive, ticks=(54, 64)) == Status.SUCCESS  # mean 59
    assert bb.get(bb.CELL) == (0, 1) and motion() == bb.STOP
    assert bb.get(bb.OFFSET_CM)[1] == pytest.approx((59 - tpc) / tpc * 60)


def test_drive_counts_ticks_since_it_started(mission):
    """Ticks before the drive began do not count."""
    set_leg((0, 0), (0, 1))
    drive = DriveOneCell(mission)
    tick(drive, ticks=(1000, 1000), range_cm=None)
    assert tick(drive, ticks=(1050, 1050)) == Status.RUNNING
    assert tick(drive, ticks=(1059, 1059)) == Status.SUCCESS


def test_obstacle_appearing_mid_cell_stops_the_robot(mission):
    """A reading inside the distance still to go plus the margin stops the robot: FAILURE."""
    set_leg((0, 0), (0, 1))
    drive = DriveOneCell(mission)
    assert tick(drive, ticks=(0, 0), range_cm=95.0) == Status.RUNNING  # 95 >= 60 + 15: clear
    assert tick(drive, ticks=(29, 29), range_cm=40.0) == Status.FAILURE  # 40 < ~30 + 15
    assert motion() == bb.STOP
    assert bb.get(bb.OFFSET_CM)[1] == pytest.approx(29 / mission.ticks_per_cell * 60)


def test_static_wall_beyond_the_next_cell_is_not_an_obstacle(mission):
    """A wall half a cell beyond the next cell's centre stays clear all the way."""
    set_leg((0, 0), (0, 1))
    drive = DriveOneCell(mission)
    tpc = mission.ticks_per_cell
    for t in range(0, 59, 5):
        travelled = t / tpc * 60
        wall = 60 + 30 - travelled  # wall at the far edge of the next cell
        assert tick(drive, ticks=(t, t), range_cm=wall) == Status.RUNNING
        assert motion().action == "forward"


def test_readings_beyond_trusted_range_and_none_are_clear(mission):
    """Readings at or above obstacle_range_cm and no echo never block."""
    set_leg((0, 0), (0, 1))
    drive = DriveOneCell(mission)
    assert tick(drive, ticks=(0, 0), range_cm=100.0) == Status.RUNNING
    assert tick(drive, ticks=(1, 1), range_cm=None) == Status.RUNNING


def test_drive_resumes_a_cell_after_a_stop(mission):
    """After a stop mid-cell the next drive only covers what is left of the cell."""
    set_leg((0, 0), (0, 1))
    first = DriveOneCell(mission)
    tick(first, ticks=(0, 0), range_cm=None)
    assert tick(first, ticks=(30, 30), range_cm=20.0) == Status.FAILURE
    second = DriveOneCell(mission)
    tick(second, ticks=(30, 30), range_cm=None)
    assert tick(second, ticks=(58, 58)) == Status.RUNNING
    assert tick(second, ticks=(59, 59)) == Status.SUCCESS


def test_stuck_encoders_fail_the_drive(mission):
    """Forward with no encoder ticks for encoder_timeout_s is a fault, with the motors stopped."""
    set_leg((0, 0), (0, 1))
    drive = DriveOneCell(mission)
    tick(drive, ticks=(0, 0), range_cm=None, now_s=0.0)
    assert tick(drive, now_s=1.9) == Status.RUNNING
    assert tick(drive, now_s=2.0) == Status.FAILURE
    assert motion() == bb.STOP and "encoders" in bb.get(bb.FAULT)


def test_align_settles_when_the_turn_step_is_wider_than_the_band(mission):
    """A robot that turns 10° a tick whatever the PWM swings across the ±2° band; after three swings it settles."""
    set_leg((0, 0), (0, 1))  # bearing 80
    align = AlignHeading(mission)
    statuses = [tick(align, heading_deg=h) for h in (74.0, 84.0, 74.0, 84.0)]  # errors +6, -4, +6, -4
    assert statuses[:3] == [Status.RUNNING] * 3
    assert statuses[3] == Status.SUCCESS and bb.get(bb.FACING) == "right"  # the third swing, the nearer side
