"""A* on the grid, as in the paper: 4-connected unit steps, f = g + h with the Manhattan distance as h."""

from __future__ import annotations

from collections.abc import Iterable
from heapq import heappop, heappush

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
    if blocked:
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

    # A heap entry is one int: f, then (g_max - g) so larger g pops first, then index * 4 + move.
    g_bits = len(closed).bit_length()
    low_bits = (len(closed) << 2).bit_length()
    low_mask = (1 << low_bits) - 1
    one_g = (1 << low_bits) if tie_break else 0
    two_f = 2 << (g_bits + low_bits)
    h = abs(start[0] - goal[0]) + abs(start[1] - goal[1])
    heap = [(((h << g_bits) | ((1 << g_bits) - 1)) << low_bits) | (s << 2)]
    while heap:
        key = heappop(heap)
        low = key & low_mask
        i = low >> 2
        if closed[i]:
            continue
        closed[i] = 2 + (low & 3)
        if i == t:
            break
        # A step towards the goal keeps f (h drops by 1), a step away adds 2.
        keep = (key >> low_bits << low_bits) - one_g
        away = keep + two_f
        c = i % width
        n = i - width
        if not closed[n]:
            heappush(heap, (keep if i >= below_goal else away) | (n << 2))
        n = i - 1
        if not closed[n]:
            heappush(heap, (keep if c > goal_col else away) | (n << 2) | 1)
        n = i + width
        if not closed[n]:
            heappush(heap, (keep if i < above_goal else away) | (n << 2) | 2)
        n = i + 1
        if not closed[n]:
            heappush(heap, (keep if c < goal_col else away) | (n << 2) | 3)
    else:
        return None
    back = (width, 1, -width, -1)  # from a cell to the cell it was reached from, by move
    path = [goal]
    i = t
    while i != s:
        i += back[closed[i] - 2]
        path.append((i // width - 1, i % width - 1))
    path.reverse()
    return path
