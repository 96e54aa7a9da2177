"""FieldSpread: how far the compass's error wanders, from what the compass and the wheels disagree on."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from btnav.localization.field import MIN_DRIVE_CM, FieldSpread


def drive(spread: FieldSpread, field_sd: float, length_cm: float, rng: np.random.Generator, cm: float = 300.0) -> None:
    """One straight drive of ``cm`` through an Ornstein-Uhlenbeck field of that spread and length, a compass
    reading every 3 cm (the wheels exact, the compass noiseless), then its end."""
    offset = field_sd * rng.standard_normal()
    driven = 0.0
    while driven <= cm:
        spread.observe(offset, 0.0, driven)
        pull = 3.0 / length_cm
        offset = offset * (1.0 - pull) + field_sd * math.sqrt(2.0 * pull) * rng.standard_normal()
        driven += 3.0
    spread.end_drive()


def test_a_compass_that_agrees_with_the_wheels_keeps_the_prior():
    """No disagreement at all (the ideal robot): the spread stays what the filter was given, never less."""
    spread = FieldSpread(2.0, 150.0, 2.0)
    for _ in range(20):
        drive(spread, 0.0, 150.0, np.random.default_rng(0))
    assert spread.sd_deg == pytest.approx(2.0)


@pytest.mark.parametrize("field_sd", [5.0, 8.0])
def test_a_field_wider_than_the_prior_is_learned_within_a_factor(field_sd):
    """A floor whose field wanders 5° or 8° (the budget robot's steel shelving), 40 drives of 3 m: the learned
    spread is within 35 % of the truth, and clearly above the 2° prior."""
    spread = FieldSpread(2.0, 90.0, 0.0)
    rng = np.random.default_rng(1)
    for _ in range(40):
        drive(spread, field_sd, 90.0, rng)
    assert 0.65 * field_sd < spread.sd_deg < 1.35 * field_sd


def test_the_drive_under_way_widens_the_spread_before_it_ends():
    """A drive whose compass has turned 12° while the wheels went straight says so at once: a robot must not
    wait for the end of the drive that shows its compass is off to widen its belief."""
    spread = FieldSpread(2.0, 150.0, 1.0)
    spread.observe(0.0, 0.0, 0.0)
    spread.observe(12.0, 0.0, 150.0)
    assert spread.sd_deg > 8.0
    assert spread.var == pytest.approx(4.0)  # the average moves only once the drive is over
    spread.end_drive()
    assert spread.var > 4.0


@given(st.floats(0.0, MIN_DRIVE_CM - 0.1), st.floats(-40.0, 40.0))
def test_a_drive_too_short_to_tell_says_nothing(cm, turn):
    """Under MIN_DRIVE_CM of driving, whatever the disagreement, the spread is the prior's."""
    spread = FieldSpread(2.0, 150.0, 1.0)
    spread.observe(0.0, 0.0, 0.0)
    spread.observe(turn, 0.0, cm)
    spread.end_drive()
    assert spread.sd_deg == pytest.approx(2.0) and spread.var == pytest.approx(4.0)
