"""ObstacleWait, TryRight / TryLeft / TryBack, Replan, RetryUntilTimeout, tick by tick."""

from __future__ import annotations

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours import ObstacleWait, Replan, RetryUntilTimeout, TryBack, TryLeft, TryRight
from btnav.behaviours.obstacles import CLEAR_S
from btnav.testing import make_mission, set_leg, set_pose, tick

#: The map does not explain a reading of 40 cm or less here (what Localise writes for a person).
UNEXPLAINED = 0.0


def test_wait_that_clears(mission):
    """Stopped and RUNNING while blocked, SUCCESS once the reading has stayed clear for CLEAR_S (one clear
    reading, a person's echo lost, is not enough)."""
    set_leg((0, 0), (0, 1))
    bb.put(bb.RANGE_EXPLAINED, UNEXPLAINED)
    wait = ObstacleWait(mission)
    assert tick(wait, range_cm=40.0, now_s=0.0) == Status.RUNNING
    assert bb.get(bb.MOTION) == bb.STOP
    assert tick(wait, range_cm=40.0, now_s=3.0) == Status.RUNNING
    assert "waiting 3.0 / 5 s" in wait.feedback_message
    assert tick(wait, range_cm=400.0, now_s=3.5) == Status.RUNNING and "making sure" in wait.feedback_message
    assert tick(wait, range_cm=40.0, now_s=3.6) == Status.RUNNING and "waiting" in wait.feedback_message
    assert tick(wait, range_cm=400.0, now_s=3.7) == Status.RUNNING
    assert tick(wait, range_cm=400.0, now_s=3.8 + CLEAR_S) == Status.SUCCESS


def test_a_wall_the_map_explains_is_no_reason_to_wait(mission):
    """A near reading the static map explains (given the belief) does not block."""
    set_leg((0, 0), (0, 1))
    bb.put(bb.RANGE_EXPLAINED, 1.0)
    wait = ObstacleWait(mission)
    assert tick(wait, range_cm=40.0, now_s=0.0) == Status.RUNNING and "clear" in wait.feedback_message
    assert tick(wait, range_cm=40.0, now_s=CLEAR_S) == Status.SUCCESS


def test_wait_that_times_out(mission):
    """Still blocked after obstacle_wait_s: FAILURE."""
    set_leg((0, 0), (0, 1))
    bb.put(bb.RANGE_EXPLAINED, UNEXPLAINED)
    wait = ObstacleWait(mission)
    assert tick(wait, range_cm=40.0, now_s=10.0) == Status.RUNNING
    assert tick(wait, range_cm=40.0, now_s=14.9) == Status.RUNNING
    assert tick(wait, range_cm=40.0, now_s=15.0) == Status.FAILURE


def test_try_right_turns_and_finds_the_way_clear():
    """Blocked facing forward, TryRight turns to the right bearing and succeeds when that way is clear."""
    m = make_mission(["...", "...", "..."], home=(2, 1), top=(0, 1))
    bb.reset(m)
    set_leg((1, 1), (0, 1))  # blocked step: forward
    right = TryRight(m)
    assert tick(right, heading_deg=350.0, range_cm=30.0, now_s=0.0) == Status.RUNNING
    assert bb.get(bb.MOTION).action == "right"
    set_pose(1.0, 1.0, 91.0)  # the belief has turned right
    assert tick(right, heading_deg=81.0, range_cm=400.0, now_s=1.0) == Status.RUNNING  # stopped: settling
    assert bb.get(bb.MOTION) == bb.STOP
    assert tick(right, heading_deg=81.0, range_cm=400.0, now_s=1.2) == Status.SUCCESS
    assert bb.get(bb.FACING) == "right"


def test_try_right_blocked_marks_the_cell():
    """A way the sensor sees blocked is remembered in /mission/blocked until now + blocked_ttl_s."""
    m = make_mission(["...", "...", "..."], home=(2, 1), top=(0, 1))
    bb.reset(m)
    set_leg((1, 1), (0, 1))
    set_pose(1.0, 1.0, 90.0)
    bb.put(bb.RANGE_EXPLAINED, UNEXPLAINED)
    right = TryRight(m)
    assert tick(right, heading_deg=80.0, range_cm=20.0, now_s=5.0) == Status.FAILURE
    assert bb.get(bb.BLOCKED) == {(1, 2): 65.0}


def test_try_into_a_wall_fails_without_turning():
    """A way into a static obstacle or off the map fails at once, with the motors stopped."""
    m = make_mission(["...", "..#", "..."], home=(2, 1), top=(0, 1))
    bb.reset(m)
    set_leg((1, 1), (0, 1))
    assert tick(TryRight(m), heading_deg=350.0, now_s=0.0) == Status.FAILURE  # (1, 2) is a wall
    assert bb.get(bb.MOTION) == bb.STOP
    set_leg((1, 0), (0, 0))
    assert tick(TryLeft(m), heading_deg=350.0) == Status.FAILURE  # (1, -1) is off the map


def test_try_directions_are_relative_to_the_blocked_way():
    """Blocked facing right: right is backward, left is forward, back is left."""
    m = make_mission(["...", "...", "..."], home=(2, 1), top=(0, 1))
    bb.reset(m)
    set_leg((1, 1), (1, 2))  # blocked step: right
    for behaviour, theta, facing in (
        (TryRight(m), 180.0, "backward"),
        (TryLeft(m), 0.0, "forward"),
        (TryBack(m), 270.0, "left"),
    ):
        set_pose(1.0, 1.0, theta)
        assert tick(behaviour, heading_deg=0.0, range_cm=400.0, now_s=0.0) == Status.SUCCESS
        assert bb.get(bb.FACING) == facing


def replanned(replan: Replan, now_s: float) -> Status:
    """Tick a Replan at ``now_s`` (it submits the solver and waits, stopped), then one tick later (a small
    mission's modelled replan time is under a tick): its status then."""
    assert tick(replan, now_s=now_s) == Status.RUNNING and bb.get(bb.MOTION) == bb.STOP
    return tick(replan, now_s=now_s + 0.05)


def test_replan_runs_off_the_tick_and_waits_stopped(mission):
    """The solver runs in a worker: RUNNING and stopped, saying how long, until the frame says the answer is ready."""
    set_leg((0, 1), (0, 2), (0, 3), (0, 4), (0, 5))
    bb.put(bb.REMAINING, ["far", "home"])
    replan = Replan(mission)
    assert tick(replan, now_s=7.0) == Status.RUNNING and bb.get(bb.PLANNER_JOB) is replan.job
    for now in (7.05, 7.1, 7.15):
        assert tick(replan, now_s=now, answered=False) == Status.RUNNING and bb.get(bb.MOTION) == bb.STOP
    assert replan.feedback_message == "replanning: 150 ms"
    assert tick(replan, now_s=7.2, answered=True) == Status.SUCCESS and bb.get(bb.PLANNER_JOB) is None
    assert bb.get(bb.EVENTS)[-1][:2] == (7.2, "replan")


def test_a_preempted_replan_leaves_no_job_behind(mission):
    """Stopped from above (INVALID), a Replan withdraws its job and leaves the motors stopped."""
    set_leg((0, 1), (0, 2), (0, 3))
    bb.put(bb.REMAINING, ["far", "home"])
    replan = Replan(mission)
    tick(replan, now_s=0.0)
    replan.stop(Status.INVALID)
    assert bb.get(bb.PLANNER_JOB) is None and bb.get(bb.MOTION) == bb.STOP


def test_replan_routes_around_the_blocked_cell(mission):
    """Replan marks the cell ahead and writes a leg around it to the next key point."""
    set_leg((0, 1), (0, 2), (0, 3), (0, 4), (0, 5))
    bb.put(bb.REMAINING, ["far", "home"])
    replan = Replan(mission)
    assert replanned(replan, 7.0) == Status.SUCCESS
    assert bb.get(bb.BLOCKED) == {(0, 2): 67.0}
    leg = bb.get(bb.LEG)
    assert leg[0] == (0, 1) and leg[-1] == (0, 5) and (0, 2) not in leg
    assert bb.get(bb.REMAINING) == ["far", "home"]


def test_replan_names_what_became_unreachable():
    """When the blockage cuts a key point off, Replan fails naming it."""
    m = make_mission(["....", "###.", "...."], home=(0, 0), shop=(2, 0))
    bb.reset(m)
    set_leg((0, 2), (0, 3), (1, 3))
    bb.put(bb.REMAINING, ["shop", "home"])
    replan = Replan(m)
    assert replanned(replan, 0.0) == Status.FAILURE
    assert "shop" in replan.feedback_message


def test_replan_reorders_the_remaining_visits():
    """A blockage that makes another key point nearer first puts it first."""
    m = make_mission(["......", ".####.", "......"], home=(0, 0), a=(0, 5), b=(2, 0))
    bb.reset(m)
    set_leg((0, 1), (0, 2), (0, 3), (0, 4), (0, 5))
    bb.put(bb.REMAINING, ["a", "b", "home"])
    assert replanned(Replan(m), 0.0) == Status.SUCCESS
    assert bb.get(bb.REMAINING) == ["b", "a", "home"]
    assert bb.get(bb.LEG)[-1] == (2, 0)


def test_retry_until_timeout(mission):
    """Every way blocked: stopped, SUCCESS (retry) before the mission timeout, FAILURE naming the cell after."""
    bb.put(bb.CELL, (0, 3))
    retry = RetryUntilTimeout(mission)
    assert tick(retry, now_s=100.0) == Status.SUCCESS
    assert tick(retry, now_s=1800.0) == Status.FAILURE
    assert "(0, 3)" in retry.feedback_message and bb.get(bb.MOTION) == bb.STOP


def test_replan_puts_a_cut_off_keypoint_last():
    """A key point the blockage cuts off waits until the reachable ones are visited, home still last."""
    m = make_mission(["......", "##.###", "##.###"], home=(0, 0), a=(0, 5), b=(2, 2))
    bb.reset(m)
    set_leg((0, 2), (1, 2), (2, 2))  # on the way down to b; (1, 2) is blocked, the only way in
    bb.put(bb.REMAINING, ["b", "a", "home"])
    replan = Replan(m)
    assert replanned(replan, 0.0) == Status.SUCCESS
    assert bb.get(bb.REMAINING) == ["a", "b", "home"]
    assert bb.get(bb.LEG)[-1] == (0, 5)
    assert "later: b" in replan.feedback_message


def test_replan_from_a_cell_marked_blocked_does_not_crash():
    """A robot standing in a cell it once saw blocked can still replan from it."""
    m = make_mission(["......."], home=(0, 0), goal=(0, 6))
    bb.reset(m)
    set_leg((0, 3), (0, 4), (0, 5), (0, 6))
    bb.put(bb.BLOCKED, {(0, 3): 100.0})
    bb.put(bb.REMAINING, ["goal", "home"])
    replan = Replan(m)
    assert replanned(replan, 1.0) == Status.FAILURE  # (0, 4) ahead is now blocked too: goal cut off
    assert "goal" in replan.feedback_message
