"""The pure geometry of a step: next step, straight runs, distance to go, steering, the blocked rule."""

from __future__ import annotations

import pytest

from btnav.behaviours.geometry import (
    MAX_STEER_DEG,
    active_blocked,
    along_and_across_cm,
    distance_to_go_cm,
    is_blocked,
    mark_blocked,
    next_step,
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
