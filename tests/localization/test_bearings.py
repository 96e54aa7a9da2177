"""The compass's view of the map: map angle to bearing and back, as the simulator bends it."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from btnav.drivers.sim.world import SimWorld
from btnav.formats.mission import Bearings
from btnav.localization.bearings import BearingMap
from tests.localization.drive import room_mission

gaps = st.lists(st.floats(40.0, 140.0), min_size=3, max_size=3).filter(lambda g: 40.0 <= 360.0 - sum(g) <= 140.0)


def _bearings(first: float, g: list[float]) -> list[float]:
    out = [first]
    for step in g:
        out.append((out[-1] + step) % 360.0)
    return out


@given(st.floats(0.0, 359.9), gaps, st.floats(0.0, 359.99))
def test_theta_undoes_bearing(first: float, g: list[float], theta: float) -> None:
    """For any clockwise bearings, theta(bearing(t)) is t again."""
    m = BearingMap(_bearings(first, g))
    back = float(m.theta(m.bearing(theta)))
    assert abs((back - theta + 180.0) % 360.0 - 180.0) < 1e-6


@given(st.floats(0.0, 359.9), gaps, st.lists(st.floats(0.0, 359.99), min_size=1, max_size=20))
def test_matches_the_simulator(first: float, g: list[float], thetas: list[float]) -> None:
    """The bearing of a map angle is the one the simulated compass reads there (before bias and noise)."""
    b = _bearings(first, g)
    world = SimWorld(room_mission(bearings=Bearings(forward=b[0], right=b[1], backward=b[2], left=b[3])))
    m = BearingMap(b)
    for th in thetas:
        world.turn_by_hand(th)
        expected = world.true_heading_bearing()
        assert abs((float(m.bearing(th)) - expected + 180.0) % 360.0 - 180.0) < 1e-9


def test_arrays_and_floats_alike() -> None:
    """An array of angles maps element by element, and the four directions land on their bearings."""
    m = BearingMap([350.0, 80.0, 170.0, 262.0])
    assert np.allclose(m.bearing(np.array([0.0, 90.0, 180.0, 270.0])), [350.0, 80.0, 170.0, 262.0])
    assert m.slope(300.0) == pytest.approx(88.0 / 90.0)


def test_refuses_bearings_that_do_not_go_clockwise() -> None:
    """Bearings that turn anticlockwise are a mistake, not a map."""
    with pytest.raises(ValueError, match="clockwise"):
        BearingMap([0.0, 270.0, 180.0, 90.0])
