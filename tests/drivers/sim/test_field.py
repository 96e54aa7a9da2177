"""The floor's magnetic field: a seeded smooth random heading offset with the configured spread and length."""

from __future__ import annotations

import math

import numpy as np
import pytest

from btnav.drivers.sim.field import MagneticField


def offsets(field: MagneticField, points: np.ndarray) -> np.ndarray:
    return np.array([field.offset_deg(float(x), float(y)) for x, y in points])


def test_over_a_wide_floor_the_offsets_spread_by_sd() -> None:
    """Averaged over fields and a floor 40 lengths wide, the offsets have mean 0 and standard deviation sd."""
    rng = np.random.default_rng(0)
    sds = []
    for seed in range(20):
        field = MagneticField(3.0, 100.0, np.random.default_rng(seed))
        values = offsets(field, rng.uniform(0, 4000, (400, 2)))
        sds.append(values.std())
        assert abs(values.mean()) < 1.0
    assert float(np.mean(sds)) == pytest.approx(3.0, rel=0.1)


def test_offsets_one_length_apart_correlate_by_0_61() -> None:
    """Pairs one correlation length apart correlate by exp(-1/2); pairs far apart not at all."""
    rng = np.random.default_rng(1)
    near, far = [], []
    for seed in range(60):
        field = MagneticField(1.0, 50.0, np.random.default_rng(seed))
        for _ in range(20):
            x, y = rng.uniform(0, 5000, 2)
            a = rng.uniform(0, 2 * math.pi)
            base = field.offset_deg(x, y)
            near.append((base, field.offset_deg(x + 50 * math.cos(a), y + 50 * math.sin(a))))
            far.append((base, field.offset_deg(x + 500 * math.cos(a), y + 500 * math.sin(a))))
    assert np.corrcoef(np.array(near).T)[0, 1] == pytest.approx(math.exp(-0.5), abs=0.08)
    assert abs(np.corrcoef(np.array(far).T)[0, 1]) < 0.1


def test_the_field_is_smooth() -> None:
    """A centimetre apart the offset barely changes (a field, not noise)."""
    field = MagneticField(5.0, 120.0, np.random.default_rng(2))
    steps = [abs(field.offset_deg(x + 1.0, 30.0) - field.offset_deg(x, 30.0)) for x in range(0, 3000, 37)]
    assert max(steps) < 0.2


def test_a_bad_spread_or_length_is_refused() -> None:
    """A negative spread or a length that is not positive is a ValueError."""
    with pytest.raises(ValueError, match="must be"):
        MagneticField(-1.0, 50.0, np.random.default_rng(0))
    with pytest.raises(ValueError, match="must be"):
        MagneticField(1.0, 0.0, np.random.default_rng(0))
