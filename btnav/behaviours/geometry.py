"""The geometry of a step, pure (no py_trees): where the next cell and the straight run are, how far they
are, how to steer back to the centre line, and when a reading means the way is blocked."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from btnav.formats.mission import Mission
from btnav.planning.grid import DIRECTIONS, Cell, Grid, direction_between, turn

__all__ = [
    "MAX_STEER_DEG",
    "active_blocked",
    "along_and_across_cm",
    "distance_to_go_cm",
    "fixing_cell",
    "sees_wall_along",
    "is_blocked",
    "mark_blocked",
    "next_step",
    "steer_deg",
    "straight_run",
    "toward_centre",
]

MAX_STEER_DEG = 12.0
#: A cell gives a position fix along an axis when a wall (or the map's edge) faces it squarely along that
#: axis within this many cells: near enough that the ultrasonic reads it to a few centimetres.
FIX_REACH_CELLS = 2
#: How far (cells of path) from a key point a place to fetch a fix is looked for.
FIX_SEARCH_CELLS = 12


def next_step(leg: list[Cell], cell: Cell) -> tuple[Cell, str] | None:
    """The next cell of ``leg`` after ``cell`` and its map direction; None at the end or off the leg."""
    try:
        i = leg.index(cell)
    except ValueError:
        return None
    if i + 1 >= len(leg):
        return None
    return leg[i + 1], direction_between(cell, leg[i + 1])


def steer_deg(mission: Mission, across_cm: float) -> float:
    """A small heading correction that brings the robot back to the centre line of its run, from
    ``across_cm`` to its right: aim at a point one cell ahead on the line."""
    return max(-MAX_STEER_DEG, min(MAX_STEER_DEG, -math.degrees(math.atan2(across_cm, mission.cell_size_cm))))


def distance_to_go_cm(mission: Mission, offset_cm: tuple[float, float], direction: str) -> float:
    """How far the robot is from the centre of the next cell in ``direction``, given its offset."""
    d_row, d_col = DIRECTIONS[direction]
    return mission.cell_size_cm - (offset_cm[0] * d_row + offset_cm[1] * d_col)


def is_blocked(mission: Mission, range_cm: float | None, to_go_cm: float) -> bool:
    """The way ahead is blocked when the reading is below the distance still to drive plus the margin.

    Readings at or beyond ``obstacle_range_cm`` (untrusted, as in the paper) and no echo are clear; so
    is a wall just beyond the next cell, which is what the distance-to-go rule is for.
    """
    b = mission.behaviour
    if range_cm is None or range_cm >= b.obstacle_range_cm:
        return False
    return range_cm < to_go_cm + b.stop_margin_cm


def straight_run(leg: list[Cell], cell: Cell) -> tuple[Cell, str] | None:
    """Where the straight part of ``leg`` from ``cell`` ends, and its direction; None off the leg.

    At the leg's last cell the run is that cell itself, in the direction of the leg's last step (drive to
    its centre); a leg of one cell has no direction: None.
    """
    try:
        i = leg.index(cell)
    except ValueError:
        return None
    if i + 1 >= len(leg):
        return (cell, direction_between(leg[i - 1], cell)) if i > 0 else None
    direction = direction_between(cell, leg[i + 1])
    j = i + 1
    while j + 1 < len(leg) and direction_between(leg[j], leg[j + 1]) == direction:
        j += 1
    return leg[j], direction


def toward_centre(mission: Mission, pose: tuple[float, float, float], cell: Cell, within_cm: float) -> str | None:
    """The map direction that brings ``pose`` to ``cell``'s centre along its larger offset, or None when the
    pose is within ``within_cm`` of the centre on both axes (at the end of a leg, what is left to drive)."""
    size = mission.cell_size_cm
    d_row, d_col = (cell[0] - pose[0]) * size, (cell[1] - pose[1]) * size
    if max(abs(d_row), abs(d_col)) <= within_cm:
        return None
    if abs(d_row) >= abs(d_col):
        return "backward" if d_row > 0 else "forward"
    return "right" if d_col > 0 else "left"


def along_and_across_cm(
    mission: Mission, pose: tuple[float, float, float], target: Cell, direction: str
) -> tuple[float, float]:
    """How far ``target``'s centre is ahead of ``pose`` along ``direction`` (cm), and how far the pose is to
    the right of the centre line through it (cm, negative: left)."""
    size = mission.cell_size_cm
    d_row, d_col = DIRECTIONS[direction]
    r_row, r_col = DIRECTIONS[turn(direction, 1)]
    dr, dc = target[0] - pose[0], target[1] - pose[1]
    return (dr * d_row + dc * d_col) * size, -(dr * r_row + dc * r_col) * size


def mark_blocked(blocked: dict[Cell, float], cells: Iterable[Cell], until_s: float) -> dict[Cell, float]:
    """A copy of ``blocked`` with ``cells`` avoided until ``until_s`` (never shortening an expiry)."""
    out = dict(blocked)
    for cell in cells:
        out[cell] = max(until_s, out.get(cell, until_s))
    return out


def active_blocked(blocked: dict[Cell, float], now_s: float) -> list[Cell]:
    """The run-time blocked cells whose expiry has not passed."""
    return [cell for cell, until in blocked.items() if until > now_s]


def sees_wall_along(grid: Grid, cell: Cell, axis: int) -> bool:
    """Whether a wall or the map's edge faces ``cell`` along ``axis`` (0: rows, 1: columns), on either side,
    within ``FIX_REACH_CELLS``: a robot there that faces it reads where it is along that axis."""
    for sign in (-1, 1):
        for k in range(1, FIX_REACH_CELLS + 1):
            near = (cell[0] + sign * k, cell[1]) if axis == 0 else (cell[0], cell[1] + sign * k)
            if not grid.in_bounds(near) or not grid.is_free(near):
                return True
    return False


def fixing_cell(grid: Grid, goal: Cell, axes: Sequence[int]) -> Cell | None:
    """The free cell nearest ``goal`` by path (not ``goal`` itself, within ``FIX_SEARCH_CELLS``) that sees a
    wall along every axis of ``axes`` (0: rows, 1: columns; the most needed first), else the nearest that sees
    one along the first of them; None when there is none: where a robot unsure at ``goal`` along those axes
    goes to find itself before it comes back."""
    wanted = list(axes)
    if not wanted:
        return None
    seen, frontier, first_partial = {goal}, [goal], None
    for _ in range(FIX_SEARCH_CELLS):
        nearer: list[Cell] = []
        for cell in frontier:
            for n in grid.neighbours(cell):
                if n in seen:
                    continue
                seen.add(n)
                nearer.append(n)
                sees = [sees_wall_along(grid, n, a) for a in wanted]
                if all(sees):
                    return n
                if first_partial is None and sees[0]:
                    first_partial = n
        frontier = nearer
    return first_partial
