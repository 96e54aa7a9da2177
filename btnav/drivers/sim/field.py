"""The magnetic field over the floor: a seeded, smooth, random heading offset (steel shelving, rebar).

The offset is a stationary Gaussian random field of standard deviation ``sd_deg`` and squared-exponential
correlation ``exp(-r^2 / (2 L^2))`` with ``L`` the correlation length, built as a sum of random cosines
(random Fourier features): smooth everywhere, defined on any floor without a grid, and costing one short
vector sum per compass sample. Over a floor many correlation lengths wide its spread is ``sd_deg``.
"""

from __future__ import annotations

import math

import numpy as np

#: Cosines in the sum: enough that a sample's offset is close to Gaussian, few enough to be cheap.
WAVES = 64


class MagneticField:
    """A heading offset in degrees at each floor position (x_cm, y_cm)."""

    def __init__(self, sd_deg: float, length_cm: float, rng: np.random.Generator) -> None:
        if not (sd_deg >= 0 and length_cm > 0):
            raise ValueError(f"field sd {sd_deg} deg and correlation length {length_cm} cm must be >= 0 and > 0")
        self.sd_deg = float(sd_deg)
        self.length_cm = float(length_cm)
        k = rng.standard_normal((2, WAVES)) / self.length_cm
        self._kx, self._ky = k[0], k[1]
        self._phase = rng.uniform(0.0, 2.0 * math.pi, WAVES)
        self._amp = self.sd_deg * math.sqrt(2.0 / WAVES)
        self._at: tuple[float, float] | None = None
        self._value = 0.0

    def offset_deg(self, x_cm: float, y_cm: float) -> float:
        """The field's heading offset at (x_cm, y_cm); the last position is remembered (a robot standing)."""
        if self._at != (x_cm, y_cm):
            self._at = (x_cm, y_cm)
            self._value = self._amp * float(np.cos(self._kx * x_cm + self._ky * y_cm + self._phase).sum())
        return self._value
