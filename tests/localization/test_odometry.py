"""Encoder counts to wheel travel, and how far the robot went in the last moments."""

from __future__ import annotations

import pytest

from btnav.localization.odometry import WheelOdometry


def test_travel_between_counts() -> None:
    """Each step gives the travel since the previous counts; the first and a missing one give none."""
    odo = WheelOdometry(ticks_per_cm=2.0, track_cm=15.0)
    assert odo.step(0.0, (10, 10)) == (0.0, 0.0)
    assert odo.step(0.05, (14, 12)) == (2.0, 1.0)
    assert odo.step(0.10, None) == (0.0, 0.0)
    assert odo.step(0.15, (18, 16)) == (2.0, 2.0)  # the missing tick's travel is carried, not lost


def test_since_looks_back() -> None:
    """How far it drove and turned over the last 0.1 s, by the encoders."""
    odo = WheelOdometry(ticks_per_cm=1.0, track_cm=10.0)
    for i in range(6):
        odo.step(0.05 * i, (3 * i, i))
    driven, turned = odo.since(0.1)
    assert driven == pytest.approx(4.0)
    assert turned == pytest.approx(2 * 2 / 10.0 * 57.29577951308232)
    assert odo.since(0.0) == (0.0, 0.0)


def test_refuses_nonsense() -> None:
    """A robot needs a positive tick count per cm and track."""
    with pytest.raises(ValueError):
        WheelOdometry(0.0, 15.0)
