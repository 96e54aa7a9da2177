"""Distance fields and matrices: breadth-first step counts, unreachable marked."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from btnav.planning import UNREACHABLE, Grid, distance_field, distance_matrix
from tests.planning.reference import bfs, cells_of, grids


@st.composite
def grids_and_cells(draw, max_cells: int = 6):
    """A random grid, some key cells of it (free or not, repeats allowed) and a few blocked cells."""
    grid = draw(grids())
    cells = draw(st.lists(cells_of(grid), min_size=1, max_size=max_cells))
    blocked = frozenset(draw(st.lists(cells_of(grid), max_size=4)))
    return grid, cells, blocked


def test_unreachable_marker_is_minus_one():
    """The marker for no way is -1, a value no step count can take."""
    assert UNREACHABLE == -1


@given(grids_and_cells(max_cells=1))
def test_field_equals_bfs(case):
    """Every cell of the field holds the BFS step count from the source, or UNREACHABLE."""
    grid, (source,), blocked = case
    field = distance_field(grid, source, blocked)
    assert field.shape == grid.shape and field.dtype == np.int32
    reached = bfs(grid, source, blocked)
    expected = np.full(grid.shape, UNREACHABLE)
    for (r, c), steps in reached.items():
        expected[r, c] = steps
    np.testing.assert_array_equal(field, expected)


@given(grids_and_cells())
def test_matrix_equals_independent_bfs(case):
    """Each entry is the BFS step count between the two cells, or UNREACHABLE when there is no way."""
    grid, cells, blocked = case
    matrix = distance_matrix(grid, cells, blocked)
    assert matrix.shape == (len(cells), len(cells))
    for i, a in enumerate(cells):
        reached = bfs(grid, a, blocked)
        for j, b in enumerate(cells):
            assert matrix[i, j] == reached.get(b, UNREACHABLE)


def test_blocked_key_cell_reaches_nothing():
    """A key cell on an obstacle has an all-UNREACHABLE row and column, its diagonal included."""
    grid = Grid.from_rows(["...", ".#.", "..."])
    matrix = distance_matrix(grid, [(0, 0), (1, 1), (2, 2)])
    assert (matrix[1] == UNREACHABLE).all() and (matrix[:, 1] == UNREACHABLE).all()
    assert matrix[0, 2] == matrix[2, 0] == 4


def test_run_time_obstacles_cut_a_corridor():
    """Blocking the only corridor makes the far side unreachable."""
    grid = Grid.from_rows(["...#...", ".......", "...#..."])
    assert distance_matrix(grid, [(0, 0), (0, 6)])[0, 1] == 8
    cut = distance_matrix(grid, [(0, 0), (0, 6)], blocked={(1, 3): 10.0})
    assert cut[0, 1] == cut[1, 0] == UNREACHABLE
    assert cut[0, 0] == cut[1, 1] == 0


def test_off_map_cell_is_unreachable():
    """A cell off the map is unreachable from everything instead of raising."""
    matrix = distance_matrix(Grid.from_rows(["..", ".."]), [(0, 0), (7, 7)])
    assert matrix[0, 0] == 0 and matrix[0, 1] == matrix[1, 0] == matrix[1, 1] == UNREACHABLE
