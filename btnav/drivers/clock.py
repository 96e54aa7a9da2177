"""The real clock of a run on hardware: the one place btnav reads wall time.

Everything else takes its time from the blackboard (``/clock/now_s``), which the runner fills from a
:class:`~btnav.drivers.base.Clock`; simulated runs use a clock that jumps instead of sleeping.
"""

from __future__ import annotations

import time

from btnav.drivers.base import Clock

__all__ = ["PacedClock", "RealClock"]


class RealClock:
    """Monotonic seconds since the clock was made; ``wait_until`` sleeps until then."""

    def __init__(self) -> None:
        self._origin = time.monotonic()

    def now_s(self) -> float:
        """Seconds since construction, from ``time.monotonic`` (never goes back, ignores clock changes)."""
        return time.monotonic() - self._origin

    def wait_until(self, t_s: float) -> None:
        """Sleep until ``now_s() >= t_s``; return at once when that time has already passed."""
        while True:
            remaining = t_s - self.now_s()
            if remaining <= 0.0:
                return
            time.sleep(remaining)


class PacedClock:
    """A simulated clock held to the wall clock, ``speed`` times faster: ``btnav run --realtime`` / ``--speed``."""

    def __init__(self, inner: Clock, speed: float = 1.0) -> None:
        self.inner = inner
        self.speed = speed
        self.wall = RealClock()
        self.offset_s = inner.now_s()

    def now_s(self) -> float:
        return self.inner.now_s()

    def wait_until(self, t_s: float) -> None:
        self.inner.wait_until(t_s)
        self.wall.wait_until((t_s - self.offset_s) / self.speed)
