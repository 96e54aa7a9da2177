"""Wheel encoders to wheel travel, tick by tick, and a short memory of it for readings that arrive late.

The encoders report cumulative signed (left, right) counts; what a filter needs is how far each wheel
rolled since the last tick. A tick without a count (a failing driver) moves nothing and the next count
carries the difference, so no travel is ever lost. The memory answers "how far did the robot drive and
turn in the last ``lag_s`` seconds" (a compass at 15 Hz, an ultrasonic's median of three pings), by the
encoders alone, which is exact enough over 50-100 ms.
"""

from __future__ import annotations

import math
from collections import deque


class WheelOdometry:
    """Cumulative encoder counts in, (left, right) wheel travel in cm since the previous call out."""

    def __init__(self, ticks_per_cm: float, track_cm: float, memory: int = 8) -> None:
        if ticks_per_cm <= 0 or track_cm <= 0:
            raise ValueError(f"ticks per cm {ticks_per_cm} and track {track_cm} cm must be positive")
        self.ticks_per_cm = float(ticks_per_cm)
        self.track_cm = float(track_cm)
        self._last: tuple[int, int] | None = None
        self._driven_cm = 0.0
        self._turned_deg = 0.0
        self._memory: deque[tuple[float, float, float]] = deque(maxlen=memory)

    def step(self, now_s: float, ticks: tuple[int, int] | None) -> tuple[float, float]:
        """Wheel travel (left, right) in cm since the last counts; (0, 0) for the first or a missing one."""
        dl = dr = 0.0
        if ticks is not None:
            if self._last is not None:
                k = 1.0 / self.ticks_per_cm
                dl = (ticks[0] - self._last[0]) * k
                dr = (ticks[1] - self._last[1]) * k
            self._last = (int(ticks[0]), int(ticks[1]))
        self._driven_cm += 0.5 * (dl + dr)
        self._turned_deg += math.degrees((dl - dr) / self.track_cm)
        self._memory.append((now_s, self._driven_cm, self._turned_deg))
        return dl, dr

    @property
    def driven_cm(self) -> float:
        """Cm driven since the start (signed: backward counts down)."""
        return self._driven_cm

    @property
    def turned_deg(self) -> float:
        """Degrees turned clockwise since the start, by the encoders."""
        return self._turned_deg

    def since(self, lag_s: float) -> tuple[float, float]:
        """(cm driven, degrees turned clockwise) over the last ``lag_s`` seconds, by the encoders (linear
        between the ticks; the oldest memory when ``lag_s`` reaches past it)."""
        if lag_s <= 0.0 or not self._memory:
            return 0.0, 0.0
        now, driven, turned = self._memory[-1]
        target = now - lag_s
        later = self._memory[-1]
        for entry in reversed(self._memory):
            if entry[0] <= target:
                span = later[0] - entry[0]
                u = (target - entry[0]) / span if span > 0.0 else 0.0
                return (
                    driven - (entry[1] + u * (later[1] - entry[1])),
                    turned - (entry[2] + u * (later[2] - entry[2])),
                )
            later = entry
        return driven - later[1], turned - later[2]
