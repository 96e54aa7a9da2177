"""The lazy range table: what the static map makes the ultrasonic read, bounded in memory."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from btnav.localization.ranges import RangeTable
from btnav.planning.raycast import cone_distance, cone_offsets
from tests.localization.drive import CELL, room_mission

MISSION = room_mission()
BLOCKED = MISSION.grid.blocked
RAYS = cone_offsets(15.0, CELL, 400.0)


def _exact(x: float, y: float, th: float) -> float:
    g = MISSION.grid
    return min(cone_distance(BLOCKED.ravel().tolist(), g.rows, g.cols, CELL, x, y, th, RAYS, 400.0), 400.0)


@settings(max_examples=60)
@given(st.integers(0, 6), st.integers(0, 7), st.integers(0, 8), st.integers(0, 8), st.integers(0, 287))
def test_exact_on_the_lattice(row: int, col: int, i: int, j: int, b: int) -> None:
    """At a lattice point and a bin's heading the cone's range lies in the table's interval (to float16 precision)."""
    if BLOCKED[row, col]:
        return
    table = RangeTable(BLOCKED, CELL, RAYS)
    x = (col + min(max(i / 8, 1e-6), 1 - 1e-6)) * CELL
    y = (row + min(max(j / 8, 1e-6), 1 - 1e-6)) * CELL
    lo, hi, _ = table.expected(np.array([x]), np.array([y]), np.array([b * 1.25]))
    exact = _exact(x, y, b * 1.25)
    tol = 0.002 * 400 + 1e-3
    assert float(lo[0]) - tol <= exact <= float(hi[0]) + tol


def test_interpolation_errors_are_covered_by_the_interval() -> None:
    """Off the lattice the cone's range falls in the interval, give or take 3 sd of a reading's noise."""
    rng = np.random.default_rng(0)
    free = np.argwhere(~BLOCKED)
    k = rng.integers(0, len(free), 400)
    x = (free[k, 1] + rng.random(400)) * CELL
    y = (free[k, 0] + rng.random(400)) * CELL
    th = rng.uniform(0.0, 360.0, 400)
    table = RangeTable(BLOCKED, CELL, RAYS)
    lo, hi, _ = table.expected(x, y, th)
    exact = np.array([_exact(*p) for p in zip(x, y, th)])
    outside = np.maximum(lo - exact, 0.0) + np.maximum(exact - hi, 0.0)
    assert np.mean(outside > 3.0 * 2.0) < 0.01


def test_walls_read_zero_and_capacity_is_bounded() -> None:
    """A pose inside a wall reads 0; a table of 3 cells visiting 12 keeps at most 3 (or what one lookup needs)."""
    table = RangeTable(BLOCKED, CELL, RAYS, capacity=3)
    wall = np.array([2.5 * CELL]), np.array([2.5 * CELL]), np.array([0.0])
    assert float(table.expected(*wall)[0][0]) == 0.0
    for col in range(8):
        for row in (0, 6):
            table.expected(np.array([(col + 0.5) * CELL]), np.array([(row + 0.5) * CELL]), np.array([90.0]))
            assert table.cells_cached <= 3


def test_a_budget_leaves_the_rest_for_later() -> None:
    """With a small budget a lookup that needs many cells says which values it has; the next fills more."""
    table = RangeTable(BLOCKED, CELL, RAYS)
    x = (np.arange(8) + 0.5) * CELL
    y = np.full(8, 0.5 * CELL)
    th = np.full(8, 180.0)
    _, _, valid = table.expected(x, y, th, budget_rays=100)
    assert valid is not None and 0 < valid.sum() < 8
    for _ in range(10):
        _, _, valid = table.expected(x, y, th, budget_rays=100)
    assert valid is None or valid.all()
