"""Many rays at once walk the grid exactly as the one-ray walk does."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from btnav.localization.rays import cast_faces, cast_many
from btnav.planning.raycast import cast

grids = st.integers(1, 9).flatmap(
    lambda r: st.integers(1, 9).flatmap(
        lambda c: st.lists(st.booleans(), min_size=r * c, max_size=r * c).map(
            lambda cells: np.array(cells, dtype=bool).reshape(r, c)
        )
    )
)


@settings(max_examples=150)
@given(grids, st.data())
def test_same_as_cast(blocked: np.ndarray, data: st.DataObject) -> None:
    """For any grid, start points and angles, each distance equals cast()'s (inf when out of reach)."""
    rows, cols = blocked.shape
    cell = 50.0
    n = data.draw(st.integers(1, 30))
    xs = data.draw(st.lists(st.floats(0.0, cols * cell - 1e-6), min_size=n, max_size=n))
    ys = data.draw(st.lists(st.floats(0.0, rows * cell - 1e-6), min_size=n, max_size=n))
    phis = data.draw(
        st.lists(
            st.one_of(st.sampled_from([0.0, 45.0, 90.0, 180.0, 270.0]), st.floats(0.0, 360.0)), min_size=n, max_size=n
        )
    )
    limit = data.draw(st.floats(10.0, 600.0))
    got = cast_many(blocked, cell, np.array(xs), np.array(ys), np.array(phis), limit)
    solid = blocked.ravel().tolist()
    for i in range(n):
        want = cast(solid, rows, cols, cell, xs[i], ys[i], phis[i], limit)
        assert got[i] == want or math.isclose(got[i], want, rel_tol=1e-9, abs_tol=1e-9), (i, got[i], want)


@settings(max_examples=50)
@given(grids, st.data())
def test_grazing_rays_hear_nothing(blocked: np.ndarray, data: st.DataObject) -> None:
    """A ray that meets its first wall flatter than the grazing angle reads inf; a squarer one its distance."""
    rows, cols = blocked.shape
    x = np.array([data.draw(st.floats(0.0, cols * 50.0 - 1e-6))])
    y = np.array([data.draw(st.floats(0.0, rows * 50.0 - 1e-6))])
    phi = np.array([data.draw(st.floats(0.0, 360.0))])
    d, square = cast_faces(blocked, 50.0, x, y, phi, 1000.0)
    g = cast_many(blocked, 50.0, x, y, phi, 1000.0, grazing_deg=45.0)
    assert 0.0 <= square[0] <= 1.0
    assert g[0] == (d[0] if square[0] >= math.sin(math.radians(45.0)) else math.inf)
