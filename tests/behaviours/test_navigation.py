"""PlanPath, AlignHeading, Drive: blackboard in, /cmd/motion out, tick by tick."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours import AlignHeading, Drive, PlanPath
from btnav.behaviours.navigation import approach_drives
from btnav.testing import make_mission, set_leg, set_pose, tick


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


# --- AlignHeading: on the believed heading (/robot/pose), toward the run's map angle ---------------------


def test_align_turns_the_shorter_way(mission):
    """Facing 10° with a run forward (0°) the shorter way is left; facing 300° it is right."""
    set_leg((1, 0), (0, 0))
    set_pose(1.0, 0.0, 10.0)
    align = AlignHeading(mission)
    assert tick(align, heading_deg=0.0) == Status.RUNNING and motion() == bb.Motion("left", 0.3)
    set_pose(1.0, 0.0, 300.0)
    assert tick(align) == Status.RUNNING and motion().action == "right"


@pytest.mark.parametrize(("theta", "status"), [(2.0, Status.SUCCESS), (358.0, Status.SUCCESS), (2.1, Status.RUNNING)])
def test_align_tolerance_edges(mission, theta, status):
    """On the run's line, within ±2° (inclusive) of its direction succeeds; just outside keeps turning."""
    set_leg((1, 0), (0, 0))
    set_pose(1.0, 0.0, theta)
    assert tick(AlignHeading(mission), heading_deg=0.0) == status


def test_align_aims_back_at_the_line_and_sets_facing(mission):
    """Ten cm left of a run to the right, it aims a little right of 90°; aligned, it stops and faces right."""
    set_leg((0, 0), (0, 1))
    set_pose(-10.0 / 60.0, 0.0, 99.5)  # row -0.17: left of the line when facing right
    align = AlignHeading(mission)
    assert tick(align, heading_deg=0.0) == Status.SUCCESS
    assert motion() == bb.STOP and bb.get(bb.FACING) == "right"
    assert "(99°" in align.feedback_message


def test_align_waits_for_the_compass_then_fails(mission):
    """No compass reading: stopped and RUNNING until compass_timeout_s, then a fault."""
    set_leg((0, 0), (0, 1))
    align = AlignHeading(mission)
    assert tick(align, heading_deg=None, now_s=1.0) == Status.RUNNING and motion() == bb.STOP
    assert tick(align, now_s=3.0) == Status.FAILURE
    assert "compass unreadable" in bb.get(bb.FAULT)


def test_align_replans_a_leg_the_robot_has_left(mission):
    """Believed one cell off its leg, the leg is planned again from where the robot is."""
    set_leg((0, 0), (0, 1), (0, 2))
    set_pose(2.0, 0.0, 0.0)
    tick(AlignHeading(mission), heading_deg=0.0)
    assert bb.get(bb.LEG)[0] == (2, 0) and bb.get(bb.LEG)[-1] == (0, 2)


# --- Drive: a straight run by the believed pose --------------------------------------------------------


def drive_along(drive: Drive, cols: list[float], **sensors: object) -> list[Status]:
    statuses = []
    for i, col in enumerate(cols):
        set_pose(0.0, col, 90.0)
        statuses.append(tick(drive, ticks=(i * 5, i * 5), now_s=0.05 * i, **sensors))
    return statuses


def test_drive_runs_the_straight_part_of_the_leg_without_stopping(mission):
    """Forward from (0, 0) through (0, 1)... to the centre of (0, 5), where the leg turns, with no stop at the
    boundaries."""
    set_leg((0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (0, 5), (1, 5))
    drive = Drive(mission)
    statuses = drive_along(drive, [0.0, 0.6, 1.2, 2.5, 3.5, 4.6, 4.95], range_cm=400.0)
    assert statuses[:-1] == [Status.RUNNING] * 6
    assert "to (0, 5)" in drive.feedback_message
    set_pose(0.0, 5.01, 90.0)
    assert tick(drive, ticks=(40, 40), now_s=0.4) == Status.SUCCESS and motion() == bb.STOP


def test_drive_stops_for_what_the_map_does_not_explain(mission):
    """A near reading the map explains (a wall) is driven on; one it does not (a person) stops: FAILURE."""
    set_leg((0, 0), (0, 1), (0, 2))
    drive = Drive(mission)
    bb.put(bb.RANGE_EXPLAINED, 1.0)
    assert drive_along(drive, [0.0, 0.2], range_cm=50.0) == [Status.RUNNING, Status.RUNNING]
    assert motion().action == "forward"
    bb.put(bb.RANGE_EXPLAINED, 0.1)
    set_pose(0.0, 0.3, 90.0)
    assert tick(drive, ticks=(20, 20), now_s=0.2) == Status.FAILURE and motion() == bb.STOP
    assert bb.get(bb.OBSTACLE_SEEN)[1] == "right"


def test_drive_stops_to_align_or_relocalise(mission):
    """Heading 30° off the way back to the line, or a belief spread past relocalise_sd_cm: stop, SUCCESS."""
    set_leg((0, 0), (0, 1), (0, 2))
    set_pose(0.0, 0.0, 90.0)
    drive = Drive(mission)
    tick(drive, ticks=(0, 0), range_cm=400.0)
    set_pose(0.0, 0.3, 120.0)
    assert tick(drive, ticks=(5, 5)) == Status.SUCCESS and "aligning again" in drive.feedback_message
    drive = Drive(mission)
    tick(drive, ticks=(5, 5))
    set_pose(0.0, 0.4, 90.0, sd_cm=30.0)
    assert tick(drive, ticks=(10, 10)) == Status.SUCCESS and "relocalise" in drive.feedback_message


def test_drive_holds_without_a_reading_and_fails_on_stuck_wheels(mission):
    """No range reading: stopped, RUNNING; driving with no ticks for encoder_timeout_s: a fault."""
    set_leg((0, 0), (0, 1))
    set_pose(0.0, 0.0, 90.0)
    drive = Drive(mission)
    assert tick(drive, ticks=(0, 0), range_cm=None, now_s=0.0) == Status.RUNNING and motion() == bb.STOP
    assert tick(drive, range_cm=400.0, now_s=1.0) == Status.RUNNING and motion().action == "forward"
    assert tick(drive, now_s=3.1) == Status.FAILURE
    assert "encoders" in bb.get(bb.FAULT)


def test_drive_holds_its_speed(mission):
    """Slower than drive_speed_cm_s, the PWM gain rises; faster, it falls."""
    set_leg((0, 0), (0, 1), (0, 2))
    set_pose(0.0, 0.0, 90.0)
    drive = Drive(mission)
    tick(drive, ticks=(0, 0), range_cm=400.0, now_s=0.0)
    bb.put(bb.SPEED_CM_S, 30.0)
    tick(drive, ticks=(5, 5), now_s=0.5)
    assert bb.get(bb.DRIVE_GAIN) > 1.0 and motion().pwm > mission.behaviour.forward_pwm
    bb.put(bb.SPEED_CM_S, 90.0)
    for k in range(20):
        tick(drive, ticks=(10 + k, 10 + k), now_s=0.55 + 0.05 * k)
    assert bb.get(bb.DRIVE_GAIN) < 1.0


def test_the_last_run_into_the_leg_end_is_split_when_one_drive_would_leave_the_robot_unsure(mission):
    """Five cells to the key point, known to 2 cm: two drives (one of 300 cm slips ± 15 cm, too much to claim
    the cell); known to 12 cm already: a drive a cell; one cell to go: one drive."""
    assert approach_drives(5, 60.0, 2.0) == 2
    assert approach_drives(5, 60.0, 12.0) == 5
    assert approach_drives(1, 60.0, 2.0) == 1
    set_leg((0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (0, 5))
    set_pose(0.0, 0.0, 90.0)
    drive = Drive(mission)
    tick(drive, ticks=(0, 0), range_cm=400.0)
    assert "to (0, 3)" in drive.feedback_message


def test_a_ping_through_a_person_seen_a_moment_ago_is_no_clear_way(mission):
    """Someone seen 0.2 s ago on this very step (AlignHeading's look ahead), then one ping that comes back clear
    (clothes absorb some): still blocked, FAILURE and stopped; once ECHO_HOLD_S has passed, clear is clear."""
    set_leg((0, 0), (0, 1), (0, 2))
    set_pose(0.0, 0.0, 90.0)
    bb.put(bb.OBSTACLE_SEEN, ((0, 0), "right", 1.0, 1.0))
    drive = Drive(mission)
    assert tick(drive, ticks=(0, 0), range_cm=400.0, now_s=1.2) == Status.FAILURE and motion() == bb.STOP
    assert "seen a moment ago" in drive.feedback_message
    drive = Drive(mission)
    assert tick(drive, ticks=(0, 0), range_cm=400.0, now_s=1.6) == Status.RUNNING and motion().action == "forward"
