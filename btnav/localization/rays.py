"""Many rays through the grid at once: the grid walk of :func:`btnav.planning.raycast.cast`, vectorised.

Instead of stepping cell by cell, every ray's crossings of column lines and of row lines within reach are
listed at once. Both lists are arithmetic progressions, so how many row crossings come before a column
crossing (a row crossing first on a tie, as ``cast`` does) is a division, not a sort; that gives the cell
each crossing leads into, and one gather says which are blocked or off the map. The nearest such crossing
is the hit. The range table fills itself in batches of tens to thousands of rays; this costs a few dozen
numpy calls per batch whatever its size.
"""

from __future__ import annotations

import math

import numpy as np

_DEG = math.pi / 180.0
_TINY = 1e-12


def cast_many(
    blocked: np.ndarray,
    cell_cm: float,
    x: np.ndarray,
    y: np.ndarray,
    phi_deg: np.ndarray,
    limit: float,
    grazing_deg: float = 0.0,
) -> np.ndarray:
    """Distance from each (x, y) cm along map angle ``phi_deg`` (0 forward, clockwise) to the first blocked
    cell or the map's edge; ``inf`` when none is within ``limit``, or when the ray meets that first wall at
    less than ``grazing_deg`` (an ultrasonic's echo glances off a wall it meets that flat)."""
    d, square = cast_faces(blocked, cell_cm, x, y, phi_deg, limit)
    if grazing_deg > 0.0:
        d = np.where(square >= math.sin(grazing_deg * _DEG), d, np.inf)
    return d


def cast_faces(
    blocked: np.ndarray, cell_cm: float, x: np.ndarray, y: np.ndarray, phi_deg: np.ndarray, limit: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(distance, squareness)`` of each ray's first hit (as :func:`cast_many` without grazing): the
    squareness is the sine of the angle between the ray and the wall it meets (1: head on); at a corner
    the squarer of the two faces counts."""
    rows, cols = blocked.shape
    solid = blocked.ravel()
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    a = np.asarray(phi_deg, dtype=float).ravel() * _DEG
    dx, dy = np.sin(a), -np.cos(a)
    col0 = np.floor(x / cell_cm)[:, None]
    row0 = np.floor(y / cell_cm)[:, None]
    k = np.arange(int(limit / cell_cm) + 2, dtype=float)  # crossings of one kind within reach, at most
    sc = np.where(dx > _TINY, 1.0, np.where(dx < -_TINY, -1.0, 0.0))[:, None]
    sr = np.where(dy > _TINY, 1.0, np.where(dy < -_TINY, -1.0, 0.0))[:, None]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        x0 = np.where(sc != 0, ((col0 + (sc > 0)) * cell_cm - x[:, None]) / dx[:, None], np.inf)
        y0 = np.where(sr != 0, ((row0 + (sr > 0)) * cell_cm - y[:, None]) / dy[:, None], np.inf)
        gx = np.where(sc != 0, cell_cm / np.abs(dx)[:, None], np.inf)
        gy = np.where(sr != 0, cell_cm / np.abs(dy)[:, None], np.inf)
        tx = np.where(sc != 0, x0 + k * gx, np.inf)
        ty = np.where(sr != 0, y0 + k * gy, np.inf)
        # Row crossings at or before each column crossing, column crossings strictly before each row one.
        rows_before = np.where(sr != 0, np.clip(np.floor((tx - y0) / gy) + 1.0, 0.0, k.size), 0.0)
        cols_before = np.where(sc != 0, np.clip(np.ceil((ty - x0) / gx), 0.0, k.size), 0.0)
    first = []
    for t, col, row in (
        (tx, col0 + sc * (k + 1.0), row0 + sr * rows_before),
        (ty, col0 + sc * cols_before, row0 + sr * (k + 1.0)),
    ):
        outside = (col < 0) | (col >= cols) | (row < 0) | (row >= rows)
        cell = np.where(outside, 0.0, row * cols + col).astype(np.intp)
        hit = (outside | solid[cell]) & (t <= limit)
        first.append(np.where(hit, t, np.inf).min(axis=1))
    on_x, on_y = first  # the nearest hit through a column line (a vertical wall), through a row line
    square = np.maximum(np.where(on_x <= on_y, np.abs(dx), 0.0), np.where(on_y <= on_x, np.abs(dy), 0.0))
    return np.minimum(on_x, on_y), square
