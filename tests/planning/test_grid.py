"""Grid.with_obstacles: run-time obstacles on top of the map."""

from __future__ import annotations

import numpy as np

from btnav.planning import Grid


def test_with_obstacles_blocks_the_cells_in_a_copy():
    """The copy has the cells blocked; the original map is unchanged."""
    grid = Grid.from_rows(["...", "..."])
    busy = grid.with_obstacles([(0, 1), (1, 2)])
    assert busy.to_rows() == [".#.", "..#"]
    assert grid.to_rows() == ["...", "..."]


def test_with_obstacles_takes_dict_keys_and_ignores_cells_off_the_map():
    """A dict cell -> expiry blocks its keys; cells off the map are ignored instead of wrapping or raising."""
    grid = Grid(np.zeros((2, 2), dtype=bool))
    busy = grid.with_obstacles({(1, 1): 4.0, (-1, 0): 1.0, (2, 5): 2.0})
    assert busy.to_rows() == ["..", ".#"]
