"""The pure geometry of a step: next step, straight runs, distance to go, steering, the blocked rule."""

from __future__ import annotations

import pytest

from btnav.behaviours.geometry import (
    MAX_STEER_DEG,
    active_blocked,
    along_and_across_cm,
    distance_to_go_cm,
    fixing_cell,
    is_blocked,
    mark_blocked,
    next_step,
    sees_wall_along,
    steer_deg,
    straight_run,
)
from btnav.testing import make_mission

MISSION = make_mission(["....", "....", "...."], home=(2, 0), far=(0, 3))


def test_next_step_follows_the_leg():
    """The cell after the robot's on the leg and its map direction; None at the end or off the leg."""
    leg = [(2, 0), (1, 0), (1, 1)]
    assert next_step(leg, (2, 0)) == ((1, 0), "forward")
    assert next_step(leg, (1, 0)) == ((1, 1), "right")
    assert next_step(leg, (1, 1)) is None and next_step(leg, (0, 0)) is None


def test_distance_to_go_counts_the_offset_along_the_way():
    """Half a cell already driven forward leaves half a cell to go; sideways offset does not count."""
    size = MISSION.cell_size_cm
    assert distance_to_go_cm(MISSION, (-size / 2, 0.0), "forward") == pytest.approx(size / 2)
    assert distance_to_go_cm(MISSION, (0.0, 7.0), "forward") == pytest.approx(size)


def test_steering_points_back_to_the_centre_line_within_limits():
    """Right of the line steers left (negative); left of it, right; far off it is capped."""
    assert steer_deg(MISSION, 10.0) < 0
    assert steer_deg(MISSION, -10.0) > 0
    assert steer_deg(MISSION, 500.0) == -MAX_STEER_DEG


def test_straight_run_ends_where_the_leg_turns():
    """From the leg's start the run goes up to the last cell before a turn; at the end it is the cell itself."""
    leg = [(2, 0), (1, 0), (0, 0), (0, 1), (0, 2)]
    assert straight_run(leg, (2, 0)) == ((0, 0), "forward")
    assert straight_run(leg, (0, 0)) == ((0, 2), "right")
    assert straight_run(leg, (0, 2)) == ((0, 2), "right")
    assert straight_run(leg, (1, 1)) is None and straight_run([(0, 0)], (0, 0)) is None


def test_along_and_across_measure_from_the_run_line():
    """Half a cell before a cell ahead and 5 cm to the left of the line through it, facing right."""
    size = MISSION.cell_size_cm
    along, across = along_and_across_cm(MISSION, (1.0 - 5.0 / size, 1.5, 90.0), (1, 2), "right")
    assert along == pytest.approx(size / 2)
    assert across == pytest.approx(-5.0)


def test_blocked_rule():
    """Blocked below distance-to-go plus the margin; no echo and untrusted readings are clear."""
    b = MISSION.behaviour
    assert is_blocked(MISSION, 40.0, 30.0)
    assert not is_blocked(MISSION, 30.0 + b.stop_margin_cm + 1, 30.0)
    assert not is_blocked(MISSION, None, 30.0)
    assert not is_blocked(MISSION, b.obstacle_range_cm, 500.0)


def test_blocked_cells_expire_and_never_shorten():
    """mark_blocked keeps the later expiry; active_blocked drops the expired."""
    blocked = mark_blocked({(0, 1): 50.0}, [(0, 1), (2, 2)], 20.0)
    assert blocked == {(0, 1): 50.0, (2, 2): 20.0}
    assert active_blocked(blocked, 30.0) == [(0, 1)]


OPEN = make_mission(["." * 10] * 7, home=(3, 5), far=(3, 9))


def test_a_cell_sees_a_wall_along_an_axis_within_two_cells():
    """The map's edge or a wall faces a cell along rows (0) or columns (1) within FIX_REACH_CELLS."""
    grid = OPEN.grid
    assert not sees_wall_along(grid, (3, 5), 0) and not sees_wall_along(grid, (3, 5), 1)
    assert sees_wall_along(grid, (1, 5), 0)  # the edge above row 0 is two cells up
    assert sees_wall_along(grid, (3, 8), 1) and sees_wall_along(grid, (3, 1), 1)
    walled = make_mission(["......", "......", "..#...", "......", "......", "......"])
    assert sees_wall_along(walled.grid, (4, 2), 0) and not sees_wall_along(walled.grid, (3, 4), 0)


def test_the_fixing_cell_is_the_nearest_that_sees_what_the_belief_lacks():
    """Unsure along columns in the middle of an open floor: the nearest cell two from an end; unsure on both
    axes: one that sees walls both ways, else one that sees the most needed axis; nothing near: None."""
    grid = OPEN.grid
    assert fixing_cell(grid, (3, 5), (1,)) == (3, 8)
    assert fixing_cell(grid, (3, 5), (1, 0)) in {(1, 8), (5, 8)}
    assert fixing_cell(grid, (3, 5), ()) is None
    wide = make_mission(["." * 40] * 7)
    assert fixing_cell(wide.grid, (3, 20), (1,)) is None  # 18 cells from either end, past FIX_SEARCH_CELLS
    assert fixing_cell(wide.grid, (3, 20), (1, 0)) is None  # the most needed axis first: none sees columns
    assert fixing_cell(wide.grid, (3, 20), (0, 1)) in {(1, 20), (5, 20)}  # rows at least, where nothing sees both
