"""A* on the grid: shortest, valid, all or nothing."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from btnav.planning import Grid, astar
from tests.planning.reference import assert_valid_path, bfs, cells_of, grids


@st.composite
def queries(draw):
    """A random grid, two cells of it and a few extra blocked cells."""
    grid = draw(grids())
    start, goal = draw(cells_of(grid)), draw(cells_of(grid))
    blocked = frozenset(draw(st.lists(cells_of(grid), max_size=6)))
    return grid, start, goal, blocked


@given(queries())
def test_length_equals_bfs_distance(query):
    """The path has exactly as many steps as a breadth-first search needs, and is None exactly when BFS finds no way."""
    grid, start, goal, blocked = query
    path = astar(grid, start, goal, blocked)
    reached = bfs(grid, start, blocked)
    if goal in reached:
        assert path is not None and len(path) - 1 == reached[goal]
    else:
        assert path is None


@given(queries())
def test_path_is_connected_free_and_avoids_blocked(query):
    """Every path runs from start to goal in single 4-neighbour steps over free cells that are not blocked."""
    grid, start, goal, blocked = query
    path = astar(grid, start, goal, blocked)
    if path is not None:
        assert_valid_path(grid, path, start, goal, blocked)


@given(queries())
def test_tie_break_changes_speed_not_length(query):
    """Without the tie-break the path may differ but is just as short."""
    grid, start, goal, blocked = query
    with_tb, without_tb = astar(grid, start, goal, blocked), astar(grid, start, goal, blocked, tie_break=False)
    assert (with_tb is None) == (without_tb is None)
    if with_tb is not None:
        assert len(with_tb) == len(without_tb)
        assert_valid_path(grid, without_tb, start, goal, blocked)


def test_start_equal_goal_is_one_cell():
    """A path from a free cell to itself is that cell alone."""
    assert astar(Grid.from_rows(["..", ".."]), (1, 0), (1, 0)) == [(1, 0)]


def test_blocked_or_off_map_ends_have_no_path():
    """A start or goal on an obstacle, in the blocked set or off the map gives None."""
    grid = Grid.from_rows(["..#", "..."])
    assert astar(grid, (0, 2), (1, 0)) is None
    assert astar(grid, (1, 0), (0, 2)) is None
    assert astar(grid, (1, 0), (0, 0), blocked=[(0, 0)]) is None
    assert astar(grid, (1, 0), (5, 5)) is None
    assert astar(grid, (-1, 0), (1, 0)) is None


def test_walled_off_goal_gives_none_not_a_half_path():
    """When a wall separates start and goal the answer is None, never the part that could be walked."""
    grid = Grid.from_rows(["..#..", "..#..", "..#.."])
    assert astar(grid, (0, 0), (2, 4)) is None


def test_blocked_may_be_a_dict_of_cells():
    """A dict of blocked cell -> expiry blocks its keys, so the path goes round them."""
    grid = Grid.from_rows([".....", ".....", "....."])
    path = astar(grid, (1, 0), (1, 4), blocked={(1, 2): 12.5, (0, 2): 3.0})
    assert path is not None and len(path) - 1 == 6
    assert (1, 2) not in path and (0, 2) not in path


def test_open_map_path_is_straight_and_shortest():
    """On an empty map the path is exactly the Manhattan distance long."""
    grid = Grid(np.zeros((40, 50), dtype=bool))
    path = astar(grid, (3, 4), (35, 47))
    assert path is not None and len(path) - 1 == 32 + 43
    assert_valid_path(grid, path, (3, 4), (35, 47))


def test_detour_around_a_wall():
    """The path goes round a wall by the shortest side."""
    grid = Grid.from_rows([".......", ".#####.", ".......", "......."])
    path = astar(grid, (0, 3), (2, 3))
    assert path is not None and len(path) - 1 == 2 + 3 + 3
