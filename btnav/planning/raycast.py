"""Rays through the grid: how far an ultrasonic cone sees before a blocked cell or the map's edge.

Shared by the simulator (what the sensor reads) and the behaviours (what the static map alone would
make it read, so that a wall seen at an angle is not taken for a person in the way).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

INF = math.inf
_DEG = math.pi / 180.0


def cone_offsets(cone_deg: float, cell_cm: float, reach_cm: float) -> list[float]:
    """Ray angles across a cone, centre first, dense enough that no cell fits between two rays within reach."""
    gap_max = math.degrees(math.atan(0.9 * cell_cm / reach_cm))
    n_rays = min(41, max(3, math.ceil(cone_deg / gap_max) + 1))
    n_rays += 1 - n_rays % 2
    step = cone_deg / (n_rays - 1)
    return [0.0] + [s * k * step for k in range(1, n_rays // 2 + 1) for s in (1.0, -1.0)]


def cast(
    solid: Sequence[bool], rows: int, cols: int, cell_cm: float, x: float, y: float, phi_deg: float, limit: float
) -> float:
    """Exact grid walk from (x, y) cm along map angle ``phi_deg`` (0 = forward, clockwise).

    ``solid[row * cols + col]`` says which cells are blocked. Returns the distance to the first blocked
    cell or the map edge, or INF when there is none within ``limit``.
    """
    a = phi_deg * _DEG
    dx = math.sin(a)
    dy = -math.cos(a)
    col, row = int(x // cell_cm), int(y // cell_cm)
    if dx > 1e-12:
        sc, tx, dtx = 1, ((col + 1) * cell_cm - x) / dx, cell_cm / dx
    elif dx < -1e-12:
        sc, tx, dtx = -1, (col * cell_cm - x) / dx, -cell_cm / dx
    else:
        sc, tx, dtx = 0, INF, INF
    if dy > 1e-12:
        sr, ty, dty = 1, ((row + 1) * cell_cm - y) / dy, cell_cm / dy
    elif dy < -1e-12:
        sr, ty, dty = -1, (row * cell_cm - y) / dy, -cell_cm / dy
    else:
        sr, ty, dty = 0, INF, INF
    while True:
        if tx < ty:
            if tx > limit:
                return INF
            t = tx
            col += sc
            if col < 0 or col >= cols:
                return t
            tx += dtx
        else:
            if ty > limit:
                return INF
            t = ty
            row += sr
            if row < 0 or row >= rows:
                return t
            ty += dty
        if solid[row * cols + col]:
            return t


def cone_distance(
    solid: Sequence[bool],
    rows: int,
    cols: int,
    cell_cm: float,
    x: float,
    y: float,
    theta_deg: float,
    offsets: Sequence[float],
    limit: float,
) -> float:
    """The nearest hit over the rays at ``theta_deg + offset``; INF when nothing is within ``limit``."""
    best, hit = limit, INF
    for off in offsets:
        d = cast(solid, rows, cols, cell_cm, x, y, theta_deg + off, best)
        if d < hit:
            hit = best = d
    return hit
