"""Slow, obviously right references the planning tests compare against (plain BFS, brute force), and strategies."""

from __future__ import annotations

import itertools
from collections import deque

import numpy as np
from hypothesis import strategies as st

from btnav.planning.grid import Cell, Grid


def bfs(grid: Grid, source: Cell, blocked: frozenset[Cell] = frozenset()) -> dict[Cell, int]:
    """Step counts from ``source`` to every free cell it reaches (empty when ``source`` is not free)."""
    if not grid.is_free(source) or source in blocked:
        return {}
    seen = {source: 0}
    queue = deque([source])
    while queue:
        cell = queue.popleft()
        for nb in grid.neighbours(cell):
            if nb not in seen and nb not in blocked:
                seen[nb] = seen[cell] + 1
                queue.append(nb)
    return seen


def assert_valid_path(grid: Grid, path: list[Cell], start: Cell, goal: Cell, blocked=frozenset()) -> None:
    """A path runs from start to goal over free, unblocked cells in single 4-neighbour steps."""
    assert path[0] == start and path[-1] == goal
    for cell in path:
        assert grid.is_free(cell) and cell not in blocked
    for a, b in zip(path, path[1:]):
        assert abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1


def brute_force(dist: np.ndarray, start: int, end: int | None) -> int:
    """The shortest closed tour from ``start`` (``end=None``) or path from ``start`` to ``end``, by trying all."""
    n = len(dist)
    inner = [i for i in range(n) if i not in (start, end)]
    best = None
    for middle in itertools.permutations(inner):
        order = [start, *middle] + ([start] if end is None else [end])
        length = sum(int(dist[a, b]) for a, b in zip(order, order[1:]))
        best = length if best is None else min(best, length)
    return best if n > 1 else 0


@st.composite
def grids(draw, max_side: int = 10) -> Grid:
    """Random small grids, from open to mostly blocked."""
    rows = draw(st.integers(1, max_side))
    cols = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.15, 0.3, 0.45]))
    seed = draw(st.integers(0, 2**32 - 1))
    return Grid(np.random.default_rng(seed).random((rows, cols)) < density)


def cells_of(grid: Grid) -> st.SearchStrategy[Cell]:
    """Any cell of ``grid``, free or blocked."""
    return st.tuples(st.integers(0, grid.rows - 1), st.integers(0, grid.cols - 1))


@st.composite
def symmetric_matrices(draw, min_n: int = 1, max_n: int = 8, high: int = 100) -> np.ndarray:
    """Random symmetric non-negative integer matrices with a zero diagonal."""
    n = draw(st.integers(min_n, max_n))
    seed = draw(st.integers(0, 2**32 - 1))
    upper = np.triu(np.random.default_rng(seed).integers(0, high, (n, n)), 1)
    return upper + upper.T
