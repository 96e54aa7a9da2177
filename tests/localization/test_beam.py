"""The beam model: a hit on the map, a nearer object, a lost echo, noise."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from btnav.localization.beam import BeamModel
from btnav.localization.params import RangeNoise

MODEL = BeamModel(RangeNoise())


@given(st.floats(1.0, 400.0), st.floats(0.0, 400.0), st.floats(0.0, 100.0))
def test_likelihood_is_positive_and_finite(expected: float, z: float, width: float) -> None:
    """Every reading has some likelihood under every expected interval: no particle is ever killed outright."""
    like = MODEL.likelihood(np.array([expected]), np.array([expected + width]), z)
    assert np.isfinite(like).all() and (like > 0).all()


@given(st.floats(60.0, 380.0))
def test_a_reading_of_the_map_is_explained_and_a_nearer_one_is_not(expected: float) -> None:
    """The hit's share is high when the reading is what the map says, low when it is much nearer."""
    e = np.array([expected])
    hit, other, _ = MODEL.terms(e, e, expected)
    assert hit[0] / (hit[0] + other[0]) > 0.9
    hit, other, _ = MODEL.terms(e, e, expected * 0.5)
    assert hit[0] / (hit[0] + other[0]) < 0.01


def test_integrates_to_about_one() -> None:
    """Over all readings the mixture is a density (the max-range band included)."""
    z = np.arange(0.0, 400.0, 0.05)
    e = np.array([150.0])
    total = sum(float(MODEL.likelihood(e, e, float(v))[0]) for v in z) * 0.05
    assert 0.9 < total < 1.1


def test_far_readings_are_trusted_less() -> None:
    """The same error costs less beyond the trusted range."""

    def ratio(e: float, off: float) -> float:
        a = np.array([e])
        return float(MODEL.likelihood(a, a, e + off)[0] / MODEL.likelihood(a, a, e)[0])

    assert ratio(80.0, 10.0) < ratio(280.0, 10.0)


def test_a_reading_inside_the_interval_fits_like_a_square_hit() -> None:
    """Anywhere between the interval's ends a reading is as likely as one of a wall met squarely."""
    lo, hi = np.array([40.0]), np.array([80.0])
    square = MODEL.likelihood(lo, lo, 40.0)[0]
    assert MODEL.likelihood(lo, hi, 60.0)[0] == square
    assert MODEL.likelihood(lo, hi, 90.0)[0] < 0.5 * square


def test_a_glancing_wall_may_or_may_not_echo() -> None:
    """With a glancing wall nearer than the echoing one, a reading of either is a hit."""
    near, far = np.array([120.0]), np.array([300.0])
    for z in (300.0, 120.0):
        hit, other, _ = MODEL.terms(near, far, z)
        assert hit[0] / (hit[0] + other[0]) > 0.8
