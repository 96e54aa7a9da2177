"""Shortest 4-connected step counts from key points: one breadth-first search per key point, all in step.

On a unit-cost grid a breadth-first search gives the same distances as the paper's A*, and one search per
key point replaces one A* per pair. The searches advance one ring at a time with numpy, all of them in
the same array operations, so the cost per ring is paid once for every key point together.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from btnav.planning.grid import Cell, Grid

#: The step count in a distance field or matrix for a cell or key point that cannot be reached.
UNREACHABLE = -1

_WALL = -2  # a blocked cell, inside the searches only


def distance_field(grid: Grid, source: Cell, blocked: Iterable[Cell] = ()) -> np.ndarray:
    """The step count from ``source`` to every cell (int32, ``UNREACHABLE`` where there is no way).

    ``blocked`` cells count as obstacles; a blocked or off-map ``source`` reaches nothing.
    """
    rings = _search(grid.with_obstacles(blocked), [source], pairs_only=False)
    return np.maximum(rings[0, 1:-1, 1:-1], UNREACHABLE)


def distance_matrix(grid: Grid, cells: Sequence[Cell], blocked: Iterable[Cell] = ()) -> np.ndarray:
    """The n x n step counts between ``cells`` (int64), ``UNREACHABLE`` where one cannot reach the other.

    A cell that is blocked or off the map reaches nothing, not even itself: its row and column are all
    ``UNREACHABLE``. The searches stop as soon as every pair is known.
    """
    grid = grid.with_obstacles(blocked)
    rings = _search(grid, cells, pairs_only=True)
    rows = np.array([c[0] for c in cells], dtype=np.intp) + 1
    cols = np.array([c[1] for c in cells], dtype=np.intp) + 1
    inside = np.array([grid.in_bounds(c) for c in cells], dtype=bool)
    found = np.full((len(cells), len(cells)), UNREACHABLE, dtype=np.int64)
    found[:, inside] = rings[:, rows[inside], cols[inside]]
    return np.maximum(found, UNREACHABLE)


def _search(grid: Grid, sources: Sequence[Cell], pairs_only: bool) -> np.ndarray:
    """Breadth-first searches from every source at once: (k, rows + 2, cols + 2) int32 step counts.

    The map is padded by a blocked border, so a neighbour index never leaves its source's layer. Cells
    not reached are -1 and blocked cells -2. With ``pairs_only`` the searches end once every source has
    reached every other one it can (cells further away may then still read -1).
    """
    padded = np.pad(grid.blocked, 1, constant_values=True)
    height, width = padded.shape
    layer = padded.size
    rings = np.tile(np.where(padded.ravel(), _WALL, -1).astype(np.int32), len(sources))
    starts = [k * layer + (r + 1) * width + c + 1 for k, (r, c) in enumerate(sources) if grid.is_free((r, c))]
    frontier = np.array(starts, dtype=np.intp)
    rings[frontier] = 0
    targets = None
    if pairs_only:
        inside = [(r + 1) * width + c + 1 for r, c in sources if grid.in_bounds((r, c))]
        targets = (np.arange(len(sources))[:, None] * layer + np.array(inside, dtype=np.intp)).ravel()
    offsets = (-width, -1, 1, width)
    ring = 0
    while frontier.size and (targets is None or (rings[targets] == -1).any()):
        ring += 1
        reached = []
        # One direction at a time: a cell reached through an earlier direction is no longer -1 for the
        # later ones, so every cell enters the next frontier once.
        for offset in offsets:
            step = frontier + offset
            step = step[rings[step] == -1]
            rings[step] = ring
            reached.append(step)
        frontier = np.concatenate(reached)
    return rings.reshape(len(sources), height, width)
