"""The beam model of the ultrasonic (Thrun, Burgard and Fox, *Probabilistic Robotics*, table 6.1).

A reading ``z`` against the range ``e`` the static map predicts is a mixture of: a hit on the map (a
Gaussian around ``e`` whose spread grows past the trusted range and with the table's own uncertainty),
an unexpected nearer object (a truncated exponential on ``[0, e)``: people), a lost echo (a narrow band at
the sensor's reach) and anything at all (uniform). The hit's share of that mixture is what
"the map explains this reading" means: a position fix, not an obstacle.
"""

from __future__ import annotations

import math

import numpy as np

from btnav.localization.params import RangeNoise

_SQRT_2PI = math.sqrt(2.0 * math.pi)


class BeamModel:
    """Likelihoods of one reading against many expected ranges."""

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
        self._var0 = noise.sd_cm**2
        self._far = noise.far_sd_per_cm
        self._trusted = noise.trusted_cm
        self._jump2 = noise.model_jump**2
        self._glance = noise.glance_echo

    def terms(
        self, expected: np.ndarray, nearest: np.ndarray, jump: np.ndarray, z: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(hit, other, peak)`` densities of reading ``z`` per expected range ``expected`` (the walls that
        echo) and ``nearest`` (every wall in the cone, glancing ones too: some floors and sensors hear
        them; ``glance_echo`` of the hit goes there): ``hit + other`` is the likelihood; ``peak`` is what
        ``hit`` would be had the reading matched the map exactly."""
        n = self.noise
        z = min(z, n.reach_cm)
        far = np.maximum(expected - self._trusted, 0.0) * self._far
        jump = jump.astype(np.float64)
        var = self._var0 + far * far + self._jump2 * (jump * jump)
        d = z - expected
        peak = self._hit / np.sqrt(var)
        g = z - nearest
        k = -0.5 / var
        hit = peak * ((1.0 - self._glance) * np.exp(k * (d * d)) + self._glance * np.exp(k * (g * g)))
        lam = self._lam
        short = np.where(
            d < 0.0, (self._short * lam * math.exp(-lam * z)) / (1.0 - np.exp(-lam * expected) + 1e-9), 0.0
        )
        flat = self._rand + (self._max if z >= n.reach_cm - n.max_width_cm else 0.0)
        return hit, short + flat, peak

    def likelihood(self, expected: np.ndarray, nearest: np.ndarray, jump: np.ndarray, z: float) -> np.ndarray:
        """p(z | e) for each expected range ``e`` (cm), nearest wall, and table uncertainty ``jump`` (cm)."""
        hit, other, _ = self.terms(expected, nearest, jump, z)
        return hit + other
