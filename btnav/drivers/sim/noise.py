"""Seeded random numbers for the simulator, handed out one at a time from blocks (one numpy call per 1024).

The same seed and the same sequence of calls give bit-identical numbers, which is what makes a simulated
run reproducible from its seed.
"""

from __future__ import annotations

import numpy as np

_BLOCK = 1024


class Noise:
    """Standard normals and uniforms in [0, 1) from one Generator, in call order."""

    __slots__ = ("rng", "_normals", "_uniforms", "_ni", "_ui")

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self._normals: list[float] = []
        self._uniforms: list[float] = []
        self._ni = self._ui = _BLOCK

    def normal(self) -> float:
        """The next standard normal."""
        i = self._ni
        if i >= _BLOCK:
            self._normals = self.rng.standard_normal(_BLOCK).tolist()
            i = 0
        self._ni = i + 1
        return self._normals[i]

    def uniform(self) -> float:
        """The next uniform in [0, 1)."""
        i = self._ui
        if i >= _BLOCK:
            self._uniforms = self.rng.random(_BLOCK).tolist()
            i = 0
        self._ui = i + 1
        return self._uniforms[i]


def substream(seed: int, purpose: int) -> np.random.Generator:
    """A Generator for one model (the field, the drive, the encoders), independent of the main stream, so
    that turning a model on leaves every other model's numbers as they were."""
    return np.random.default_rng([abs(int(seed)), purpose, int(seed < 0)])
