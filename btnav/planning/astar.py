"""A* on the grid, as in the paper: 4-connected unit steps, f = g + h with the Manhattan distance as h."""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable

import numpy as np

from btnav.planning.grid import Cell, Grid


def astar(
    grid: Grid, start: Cell, goal: Cell, blocked: Iterable[Cell] = (), *, tie_break: bool = True
) -> list[Cell] | None:
    """The shortest 4-connected path from ``start`` to ``goal``, both ends included, or None when there is none.

    ``blocked`` cells (any iterable of cells, e.g. a dict cell -> expiry) count as obstacles on top of the
    map's. Ties in f go to the node with the larger g, which on open maps follows one straight-ish line
    instead of filling the whole diamond of equal f; ``tie_break=False`` exists only to measure that.
    """
    grid = grid.with_obstacles(blocked)
    if not (grid.is_free(start) and grid.is_free(goal)):
        return None
    if start == goal:
        return [start]
    width = grid.cols + 2
    # The map padded by one blocked cell on every side, as flat bytes: no bounds checks in the loop.
    # A cell's byte is 1 for an obstacle and 2 + d once closed, d being the move (0..3) that reached it.
    closed = bytearray(np.pad(grid.blocked, 1, constant_values=True).tobytes())
    s = (start[0] + 1) * width + start[1] + 1
    t = (goal[0] + 1) * width + goal[1] + 1
    goal_col = goal[1] + 1
    above_goal = t - goal_col  # first index of the goal's row
    below_goal = above_goal + width  # first index of the row after it

    # f only ever grows by 0 (a step towards the goal) or 2 (a step away), so the open list is two buckets:
    # this f and the next. An entry is one int, g above index * 4 + move. Taken last-in first-out from a
    # bucket sorted by g, the entry with the largest g always comes first: the children of the entry just
    # taken have a larger g than anything left. Without the tie-break a bucket is first-in first-out.
    low_bits = (len(closed) << 2).bit_length()
    low_mask = (1 << low_bits) - 1
    bucket = deque([s << 2])
    while bucket:
        now = bucket.append
        take = bucket.pop if tie_break else bucket.popleft
        following: list[int] = []
        later = following.append
        while bucket:
            entry = take()
            i = (entry & low_mask) >> 2
            if closed[i]:
                continue
            closed[i] = 2 + (entry & 3)
            if i == t:
                return _path(closed, width, s, t)
            step = (entry | low_mask) + 1  # g + 1, index and move cleared
            c = i % width
            n = i - width
            if not closed[n]:
                if i >= below_goal:
                    now(step | (n << 2))
                else:
                    later(step | (n << 2))
            n = i - 1
            if not closed[n]:
                if c > goal_col:
                    now(step | (n << 2) | 1)
                else:
                    later(step | (n << 2) | 1)
            n = i + width
            if not closed[n]:
                if i < above_goal:
                    now(step | (n << 2) | 2)
                else:
                    later(step | (n << 2) | 2)
            n = i + 1
            if not closed[n]:
                if c < goal_col:
                    now(step | (n << 2) | 3)
                else:
                    later(step | (n << 2) | 3)
        if tie_break:
            following.sort()
        bucket = deque(following)
    return None


def _path(closed: bytearray, width: int, s: int, t: int) -> list[Cell]:
    """The cells from flat index ``s`` to ``t``, walking back along the moves recorded in ``closed``."""
    back = (width, 1, -width, -1)  # from a cell to the cell it was reached from, by move
    path = [(t // width - 1, t % width - 1)]
    i = t
    while i != s:
        i += back[closed[i] - 2]
        path.append((i // width - 1, i % width - 1))
    path.reverse()
    return path
