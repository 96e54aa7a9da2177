"""The beam model: a hit on the map, a nearer object, a lost echo, noise."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from btnav.localization.beam import BeamModel
from btnav.localization.params import RangeNoise

MODEL = BeamModel(RangeNoise())


@given(st.floats(1.0, 400.0), st.floats(0.0, 400.0), st.floats(0.0, 50.0))
def test_likelihood_is_positive_and_finite(expected: float, z: float, jump: float) -> None:
    """Every reading has some likelihood under every expected range: no particle is ever killed outright."""
    like = MODEL.likelihood(np.array([expected]), np.array([expected]), np.array([jump]), z)
    assert np.isfinite(like).all() and (like > 0).all()


@given(st.floats(60.0, 380.0))
def test_a_reading_of_the_map_is_explained_and_a_nearer_one_is_not(expected: float) -> None:
    """The hit's share is high when the reading is what the map says, low when it is much nearer."""
    e, j = np.array([expected]), np.array([0.0])
    hit, other, _ = MODEL.terms(e, e, j, expected)
    assert hit[0] / (hit[0] + other[0]) > 0.9
    hit, other, _ = MODEL.terms(e, e, j, expected * 0.5)
    assert hit[0] / (hit[0] + other[0]) < 0.01


def test_integrates_to_about_one() -> None:
    """Over all readings the mixture is a density (the max-range band included)."""
    z = np.arange(0.0, 400.0, 0.05)
    e = np.array([150.0])
    total = sum(float(MODEL.likelihood(e, e, np.array([0.0]), float(v))[0]) for v in z) * 0.05
    assert 0.9 < total < 1.1


def test_far_readings_are_trusted_less() -> None:
    """The same error costs less beyond the trusted range, and less where the table is unsure."""

    def ratio(e: float, jump: float, off: float) -> float:
        a, j = np.array([e]), np.array([jump])
        return float(MODEL.likelihood(a, a, j, e + off)[0] / MODEL.likelihood(a, a, j, e)[0])

    near, far, unsure = ratio(80.0, 0.0, 10.0), ratio(280.0, 0.0, 10.0), ratio(80.0, 20.0, 10.0)
    assert near < far and near < unsure


def test_a_glancing_wall_may_or_may_not_echo() -> None:
    """With a glancing wall nearer than the echoing one, a reading of either is a hit."""
    e, near, j = np.array([300.0]), np.array([120.0]), np.array([0.0])
    for z in (300.0, 120.0):
        hit, other, _ = MODEL.terms(e, near, j, z)
        assert hit[0] / (hit[0] + other[0]) > 0.8
