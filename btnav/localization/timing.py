"""How old a sensor's reading is when the robot reads it, learned from how often the reading repeats.

A compass that samples on its own (an HMC5883L at 15 Hz under a 20 Hz loop) hands the same sample to
two ticks now and then; an ultrasonic read through gpiozero pings every 60 ms and reports the median of
its last three pings, so its value repeats and lags by one to two ping periods. A sensor sampled at
every read never repeats a noisy value. While the robot moves (a standing robot's readings may repeat
for other reasons), the share of ticks that bring a fresh value gives the sensor's period, and so the
age of what it reports: 0 for a sensor sampled at the read, else the average age of a held sample plus,
for a median of ``median_of`` samples, the middle sample's place in the queue.
"""

from __future__ import annotations

#: How fast the share of fresh readings follows what the ticks show (per tick, while moving).
RATE = 0.02
#: At least this share fresh: the sensor is sampled at every read (or faster than the loop).
FRESH = 0.97


class ReadingAge:
    """The age (s) of one sensor's readings; ``median_of`` samples in its median (1: none)."""

    def __init__(self, median_of: int = 1, fresh_share: float = 1.0) -> None:
        self.median_of = int(median_of)
        self.fresh_share = float(fresh_share)
        self._last: float | None = None
        self._tick_s = 0.05

    def observe(self, value: float | None, tick_s: float, moving: bool) -> bool:
        """One tick's reading (None: unreadable), the time since the last tick and whether the robot moved
        in between; True when the value is new."""
        fresh = value is not None and value != self._last
        if value is not None:
            if moving and self._last is not None and tick_s > 0.0:
                self.fresh_share += RATE * ((1.0 if fresh else 0.0) - self.fresh_share)
                self._tick_s += RATE * (tick_s - self._tick_s)
            self._last = value
        return fresh

    @property
    def age_s(self) -> float:
        """The average age of a fresh reading: 0 for a sensor sampled at each read."""
        if self.fresh_share >= FRESH:
            return 0.0
        period = self._tick_s / max(self.fresh_share, 0.05)
        held = 0.5 * self._tick_s  # a sample taken at some moment since the last tick
        return held + period * (self.median_of // 2)

    @property
    def age_sd_s(self) -> float:
        """The spread of that age (a held sample: uniform over the last tick)."""
        return 0.0 if self.fresh_share >= FRESH else self._tick_s / 12.0**0.5
