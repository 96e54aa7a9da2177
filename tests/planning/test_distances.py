"""Distance fields and matrices: breadth-first step counts, unreachable marked."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from btnav.planning import UNREACHABLE, Grid, distance_field, distance_matrix, distances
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


@pytest.mark.parametrize("search_bytes, small", [(1, 0), (1, 10**9), (10**9, 0)])
@settings(max_examples=60, deadline=None)
@given(case=grids_and_cells(max_cells=8))
def test_batches_and_ring_modes_change_nothing(search_bytes, small, case):
    """One source per batch or all in one, rings in numpy or in plain Python: the same matrix and field."""
    grid, cells, blocked = case
    expected_matrix = distance_matrix(grid, cells, blocked)
    expected_field = distance_field(grid, cells[0], blocked)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(distances, "SEARCH_BYTES", search_bytes)
        patch.setattr(distances, "_SMALL", small)
        np.testing.assert_array_equal(distance_matrix(grid, cells, blocked), expected_matrix)
        np.testing.assert_array_equal(distance_field(grid, cells[0], blocked), expected_field)


def test_open_rectangles_need_no_search(monkeypatch):
    """Pairs whose rectangle holds no obstacle are Manhattan apart without a search; the others are searched."""
    searched = []
    monkeypatch.setattr(distances, "_search_pairs", lambda grid, cells, sources, *rest: searched.extend(sources))
    grid = Grid.from_rows(["......", "......", "..#...", "......"])
    matrix = distance_matrix(grid, [(0, 0), (0, 5), (3, 0), (3, 5)])
    assert matrix[0, 1] == 5 and matrix[0, 2] == 3 and matrix[1, 3] == 3 and matrix[2, 3] == 5
    assert searched == [0, 1]  # 0-3 and 1-2 span the wall; 1-2 is found from 1, 3 is never a source


def test_search_memory_is_bounded_by_the_map(monkeypatch):
    """The searches hold at most SEARCH_BYTES (or one map's layer), however many key points there are."""
    sizes = []
    walls = distances._walls
    monkeypatch.setattr(distances, "_walls", lambda grid, layers: sizes.append(layers) or walls(grid, layers))
    monkeypatch.setattr(distances, "SEARCH_BYTES", 3 * 12 * 12)
    grid = Grid.from_rows(["." * 10] * 5 + [".########."] + ["." * 10] * 4)
    cells = [(r, c) for r in (0, 9) for c in range(10)]
    matrix = distance_matrix(grid, cells)
    assert max(sizes) == 3 and len(sizes) == 4  # the 10 top cells in batches of 3; the bottom ones are found
    for i, a in enumerate(cells):
        reached = bfs(grid, a)
        assert [matrix[i, j] for j in range(len(cells))] == [reached[b] for b in cells]


def test_long_corridor_is_searched_in_python():
    """A serpentine corridor (thousands of one-cell rings) is searched exactly."""
    rows = []
    for r in range(41):
        if r % 2 == 0:
            rows.append("." * 60)
        else:
            rows.append(("#" * 59 + ".") if r % 4 == 1 else ("." + "#" * 59))
    grid = Grid.from_rows(rows)
    far = (40, 59 if (40 // 2) % 2 == 0 else 0)
    matrix = distance_matrix(grid, [(0, 0), far])
    assert matrix[0, 1] == bfs(grid, (0, 0))[far]
