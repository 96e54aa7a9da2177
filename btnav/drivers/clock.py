"""The real clock of a run on hardware: the one place btnav reads wall time.

Everything else takes its time from the blackboard (``/clock/now_s``), which the runner fills from a
:class:`~btnav.drivers.base.Clock`; simulated runs use a clock that jumps instead of sleeping.
"""

from __future__ import annotations

import time

__all__ = ["RealClock"]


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
