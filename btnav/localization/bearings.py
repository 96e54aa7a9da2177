"""The compass's view of the map: a map angle to the bearing it reads, and back, through the four measured
bearings (piecewise-linear between them, as the simulator and a real indoor field both bend it).

Map angles grow clockwise from map-forward (0 forward, 90 right, 180 backward, 270 left). Both directions
work on floats and numpy arrays alike (``np.interp``), so a filter maps all its particles in one call.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from btnav.angles import bearing_gaps

_QUARTERS = np.array([0.0, 90.0, 180.0, 270.0, 360.0])


class BearingMap:
    """The piecewise-linear map between map angles and compass bearings of one mission.

    ``bearings`` are those of forward, right, backward and left, in that (clockwise) order.
    """

    def __init__(self, bearings: Sequence[float]) -> None:
        gaps = bearing_gaps([float(b) for b in bearings])
        if gaps is None:
            raise ValueError(f"bearings {list(bearings)} (forward, right, backward, left) do not go round clockwise")
        first = float(bearings[0])
        self._unwrapped = np.array(
            [first, first + gaps[0], first + gaps[0] + gaps[1], first + 360.0 - gaps[3], first + 360.0]
        )
        self._first = first
        self._slopes = [g / 90.0 for g in gaps]

    def bearing(self, theta_deg: np.ndarray | float) -> np.ndarray | float:
        """The bearing a perfect compass reads at map angle ``theta_deg`` (any real), in [0, 360)."""
        return np.interp(np.mod(theta_deg, 360.0), _QUARTERS, self._unwrapped) % 360.0

    def theta(self, bearing_deg: np.ndarray | float) -> np.ndarray | float:
        """The map angle in [0, 360) at which a perfect compass reads ``bearing_deg``."""
        lifted = np.mod(np.subtract(bearing_deg, self._first), 360.0) + self._first
        return np.interp(lifted, self._unwrapped, _QUARTERS) % 360.0

    def slope(self, theta_deg: float) -> float:
        """Degrees of bearing per degree of map angle at ``theta_deg`` (1 when the bearings are 90° apart)."""
        return self._slopes[min(int((theta_deg % 360.0) // 90.0), 3)]
