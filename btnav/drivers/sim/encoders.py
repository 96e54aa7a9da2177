"""The simulated wheel encoders: signed cumulative (left, right) counts of each wheel's own travel.

A wheel's edges are ``floor(travel / circumference * counts per revolution)`` (x2 on both edges); the
world adds the travel as the wheels turn (nothing during a ``none`` or ``dead`` window: no pulses). Of the
edges since the last read, each is missed with probability ``encoder_miss_rate`` and counted twice with
probability ``encoder_bounce_rate`` (binomial draws from the encoders' own random stream, so how often
they are read does not change the odds).
"""

from __future__ import annotations

import math

import numpy as np

from btnav.drivers.sim.faults import NEVER, FaultWindows
from btnav.formats.mission import Mission
from btnav.formats.scenario import SimRobotConfig


class EncoderModel:
    """The counters of both wheels; ``wl`` / ``wr`` are the wheels' travel in cm, ``counting`` the gate."""

    def __init__(self, mission: Mission, robot: SimRobotConfig, faults: FaultWindows, rng: np.random.Generator) -> None:
        self._per_cm = mission.robot.counts_per_rev / float(mission.robot.wheel_circumference_cm)
        self._faults = faults
        self._miss = float(robot.encoder_miss_rate)
        self._bounce = float(robot.encoder_bounce_rate)
        self._rng = rng
        self.wl = self.wr = 0.0
        self.counting = True
        self._seen = [0, 0]
        self._extra = [0, 0]
        self._last: object = NEVER

    def _edges(self) -> tuple[int, int]:
        k = self._per_cm
        return (math.floor(self.wl * k + 1e-9), math.floor(self.wr * k + 1e-9))

    def _miscount(self, edges: tuple[int, int]) -> tuple[int, int]:
        """The counts with missed and doubled edges since the last read added in."""
        for i in (0, 1):
            new = edges[i] - self._seen[i]
            if new:
                n = abs(new)
                missed = int(self._rng.binomial(n, self._miss)) if self._miss else 0
                doubled = int(self._rng.binomial(n - missed, self._bounce)) if self._bounce else 0
                self._extra[i] += (doubled - missed) if new > 0 else (missed - doubled)
                self._seen[i] = edges[i]
        return (edges[0] + self._extra[0], edges[1] + self._extra[1])

    def read(self, t: float) -> tuple[int, int]:
        """Cumulative (left, right) counts at time ``t``, under the encoders' faults."""
        value = self._edges()
        if self._miss or self._bounce:
            value = self._miscount(value)
        f = self._faults.at(t) if self._faults.faults else None
        if f is not None:
            if f.kind == "error":
                raise self._faults.error(f, t)
            if f.kind == "stuck":
                if self._last is NEVER:
                    self._last = value
                return self._last  # type: ignore[return-value]
        self._last = value
        return value
