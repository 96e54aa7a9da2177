"""The beam model of the ultrasonic (Thrun, Burgard and Fox, *Probabilistic Robotics*, table 6.1).

A reading ``z`` against what the static map predicts is a mixture of: a hit on the map, an unexpected
nearer object (a truncated exponential on ``[0, lo)``: people), a lost echo (a narrow band at the
sensor's reach) and anything at all (uniform). The map predicts an interval ``[lo, hi]`` rather than one
range (the range table: a cone whose edges are fuzzy, walls that may or may not echo at a glancing
angle), and a hit is a Gaussian in how far the reading falls outside it, its spread growing past the
trusted range. A reading anywhere inside the interval fits as well as a reading of a wall met squarely:
an interval that says little must not count against the particles in it. A map with nothing within
reach predicts the sensor's longest reading, not a wall at the reach. The hit's share of the mixture is
what "the map explains this reading" means: a position fix, not an obstacle.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from btnav.localization.params import RangeNoise

_SQRT_2PI = math.sqrt(2.0 * math.pi)


class BeamModel:
    """Likelihoods of one reading against many predicted intervals."""

    def __init__(self, noise: RangeNoise) -> None:
        self.noise = noise
        total = noise.z_hit + noise.z_short + noise.z_max + noise.z_rand
        if total <= 0:
            raise ValueError("the beam model's shares z_hit, z_short, z_max, z_rand must not all be 0")
        self._hit = noise.z_hit / total / _SQRT_2PI
        self._short = noise.z_short / total
        self._max = noise.z_max / total / noise.max_width_cm
        self._rand = noise.z_rand / total / noise.reach_cm
        self._lam = 1.0 / noise.short_scale_cm
        self._edge = noise.reach_cm - noise.max_width_cm

    def spread_cm(self, z: Any) -> Any:
        """The noise of a reading ``z`` of the map (a float, or an array of them): the datasheet's, growing
        past the trusted range."""
        n = self.noise
        far = np.maximum(z - n.trusted_cm, 0.0) * n.far_sd_per_cm
        return np.sqrt(n.sd_cm**2 + far * far)

    def terms(self, lo: np.ndarray, hi: np.ndarray, z: Any) -> tuple[np.ndarray, np.ndarray, Any]:
        """``(hit, other, peak)`` densities of reading ``z`` per predicted interval ``[lo, hi]`` (``z`` one float
        for every interval, or an array of readings broadcast against them): ``hit + other`` is the
        likelihood; ``peak`` is what ``hit`` is for a reading inside its interval."""
        z = np.minimum(z, self.noise.reach_cm)
        sd = self.spread_cm(z)
        peak = self._hit / sd
        out = np.maximum(lo - z, 0.0) + np.maximum(z - hi, 0.0)
        hit = np.where(lo < self._edge, peak * np.exp((-0.5 / (sd * sd)) * (out * out)), 0.0)
        lam = self._lam
        short = np.where(z < lo, (self._short * lam * np.exp(-lam * z)) / (1.0 - np.exp(-lam * lo) + 1e-9), 0.0)
        flat = self._rand + np.where(z >= self._edge, self._max, 0.0)
        return hit, short + flat, peak

    def likelihood(self, lo: np.ndarray, hi: np.ndarray, z: float) -> np.ndarray:
        """p(z | [lo, hi]) for each predicted interval (cm)."""
        hit, other, _ = self.terms(lo, hi, z)
        return hit + other
