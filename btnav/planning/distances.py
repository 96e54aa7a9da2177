"""Shortest 4-connected step counts between key points, in a working memory that does not grow with their number.

On a unit-cost grid a breadth-first search gives the same distances as the paper's A*, and one search per
key point replaces one A* per pair. Two things keep a big floor cheap (issue 15):

- A pair whose bounding rectangle holds no obstacle is exactly its Manhattan distance apart (a staircase
  path inside the rectangle is as short as any), which a summed-area table tells for every pair at once.
  Only the other pairs are searched for.
- The searches advance one ring at a time with numpy, a batch of sources in the same array operations,
  so the cost per ring is paid once per batch. A batch is as many sources as fit in ``SEARCH_BYTES`` of
  one byte per cell each, so the memory is bounded by the map, never by key points x cells; a batch
  stops once its sources have reached every key point still asked of them, and a pair found from one
  end is not searched for from the other. Rings of a few cells (a corridor) are stepped in plain
  Python, where numpy's cost per call would dominate.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence

import numpy as np

from btnav.planning.grid import Cell, Grid

#: The step count in a distance field or matrix for a cell or key point that cannot be reached.
UNREACHABLE = -1
#: The most bytes the batched searches hold at once (one byte per cell per source in a batch).
SEARCH_BYTES = 64 * 1024 * 1024


def distance_field(grid: Grid, source: Cell, blocked: Iterable[Cell] = ()) -> np.ndarray:
    """The step count from ``source`` to every cell (int32, ``UNREACHABLE`` where there is no way).

    ``blocked`` cells count as obstacles; a blocked or off-map ``source`` reaches nothing.
    """
    grid = grid.with_obstacles(blocked)
    width = grid.cols + 2
    field = np.full((grid.rows + 2) * width, UNREACHABLE, dtype=np.int32)
    if grid.is_free(source):
        start = (source[0] + 1) * width + source[1] + 1
        field[start] = 0
        for _ in _search(_walls(grid, 1), [start], width, field):
            pass
    return field.reshape(grid.rows + 2, width)[1:-1, 1:-1].copy()


def distance_matrix(grid: Grid, cells: Sequence[Cell], blocked: Iterable[Cell] = ()) -> np.ndarray:
    """The n x n step counts between ``cells`` (int64), ``UNREACHABLE`` where one cannot reach the other.

    A cell that is blocked or off the map reaches nothing, not even itself: its row and column are all
    ``UNREACHABLE``.
    """
    grid = grid.with_obstacles(blocked)
    n = len(cells)
    found = np.full((n, n), UNREACHABLE, dtype=np.int64)
    on = np.flatnonzero([grid.is_free(c) for c in cells])
    if not on.size:
        return found
    rows = np.array([cells[i][0] for i in on.tolist()], dtype=np.intp)
    cols = np.array([cells[i][1] for i in on.tolist()], dtype=np.intp)
    wanted = np.zeros((n, n), dtype=bool)  # pairs only a search can tell
    table = np.zeros((grid.rows + 1, grid.cols + 1), dtype=np.int32)  # blocked cells above and left of each
    np.cumsum(np.cumsum(grid.blocked, axis=0, dtype=np.int32), axis=1, out=table[1:, 1:])
    for lo in range(0, len(on), _BLOCK):  # in blocks of rows, so the temporaries stay small however many points
        part = slice(lo, lo + _BLOCK)
        manhattan = np.abs(rows[part, None] - rows[None, :]) + np.abs(cols[part, None] - cols[None, :])
        open_box = _obstacle_free_boxes(table, rows[part], cols[part], rows, cols)
        found[np.ix_(on[part], on)] = np.where(open_box, manhattan, UNREACHABLE)
        wanted[np.ix_(on[part], on)] = ~open_box
    batch_size = max(1, SEARCH_BYTES // ((grid.rows + 2) * (grid.cols + 2)))
    batch: list[int] = []
    targets: list[np.ndarray] = []
    for i in range(n):
        if wanted[i].any():
            batch.append(i)
            targets.append(np.flatnonzero(wanted[i]))
            wanted[:, i] = False  # a pair found from i is not searched for again from the other end
        if batch and (len(batch) == batch_size or i == n - 1):
            _search_pairs(grid, cells, batch, targets, found)
            batch, targets = [], []
    return found


_BLOCK = 256  # rows of the pair tables worked on at once
_SMALL = 16  # rings with at most this many cells are stepped in plain Python
_OPEN, _SEEN, _TARGET = 0, 1, 2  # a cell's byte in the searches: not reached, reached (or a wall), a target


def _obstacle_free_boxes(
    table: np.ndarray, rows: np.ndarray, cols: np.ndarray, other_rows: np.ndarray, other_cols: np.ndarray
) -> np.ndarray:
    """For every cell a x cell b: whether the rectangle they span holds no blocked cell, by the summed-area table."""
    top = np.minimum(rows[:, None], other_rows[None, :])
    bottom = np.maximum(rows[:, None], other_rows[None, :]) + 1
    left = np.minimum(cols[:, None], other_cols[None, :])
    right = np.maximum(cols[:, None], other_cols[None, :]) + 1
    inside = table[bottom, right] - table[top, right] - table[bottom, left] + table[top, left]
    return inside == 0


def _walls(grid: Grid, layers: int) -> np.ndarray:
    """``layers`` copies of the map padded by a wall, one byte a cell: _SEEN for walls, _OPEN for free cells."""
    padded = np.pad(grid.blocked, 1, constant_values=True).ravel().view(np.uint8)
    return np.tile(padded, layers)


def _search_pairs(
    grid: Grid, cells: Sequence[Cell], sources: list[int], targets: list[np.ndarray], found: np.ndarray
) -> None:
    """Search from each of ``sources`` (indices of ``cells``) until it reached its ``targets``; fill ``found``."""
    width = grid.cols + 2
    layer = (grid.rows + 2) * width
    flat = [(r + 1) * width + c + 1 for r, c in cells]
    seen = _walls(grid, len(sources))
    wants: dict[int, list[int]] = {}  # flat index of a target in a source's layer -> the key points there
    for k, wanted in enumerate(targets):
        for j in wanted.tolist():
            wants.setdefault(k * layer + flat[j], []).append(j)
    seen[list(wants)] = _TARGET
    starts = [k * layer + flat[s] for k, s in enumerate(sources)]
    left = sum(len(t) for t in targets)
    for ring, hits in _search(seen, starts, width):
        for h in hits:
            i = sources[h // layer]
            for j in wants[h]:
                found[i, j] = found[j, i] = ring
                left -= 1
        if not left:
            return


def _search(
    seen: np.ndarray, starts: list[int], width: int, field: np.ndarray | None = None
) -> Iterator[tuple[int, list[int]]]:
    """Breadth-first searches through ``seen`` (one byte a cell, layers of a padded map side by side) from ``starts``.

    Marks the starts reached (ring 0), then steps ring by ring; yields each ring's number with the
    _TARGET cells first reached in it, and writes the ring number of every cell reached into ``field``
    when given. A padded map's wall keeps every step inside its own layer. Ends when no cell is left to
    reach (or when the caller stops).
    """
    offsets = (-width, -1, 1, width)
    seen[starts] = _SEEN
    frontier: list[int] | np.ndarray = list(starts)
    ring = 0
    view = seen.data  # item access from Python without numpy's cost per call
    rings = None if field is None else field.data
    while len(frontier):
        ring += 1
        hits: list[int] = []
        if len(frontier) <= _SMALL:
            reached = []
            for i in frontier if isinstance(frontier, list) else frontier.tolist():
                for offset in offsets:
                    j = i + offset
                    state = view[j]
                    if state != _SEEN:
                        view[j] = _SEEN
                        reached.append(j)
                        if state == _TARGET:
                            hits.append(j)
            if rings is not None:
                for j in reached:
                    rings[j] = ring
            frontier = reached
        else:
            steps = []
            at = np.asarray(frontier, dtype=np.intp)
            # One direction at a time: a cell reached through an earlier direction is seen for the later
            # ones, so every cell enters the next frontier once.
            for offset in offsets:
                step = at + offset
                states = seen[step]
                new = states != _SEEN
                step = step[new]
                if states.max() == _TARGET:  # rare: a reduction is cheaper than a mask every time
                    hits += step[states[new] == _TARGET].tolist()
                seen[step] = _SEEN
                steps.append(step)
            frontier = np.concatenate(steps)
            if field is not None:
                field[frontier] = ring
        if hits:
            yield ring, hits
