"""The histogram filter: the other candidate, which also tracks a driven robot."""

from __future__ import annotations

import math

import numpy as np

from btnav.formats.scenario import SimRobotConfig
from btnav.localization.histogram import HistogramFilter
from btnav.localization.params import LocalizationParams, RangeNoise
from tests.localization.drive import CELL, LOOP, drive, room_mission

MISSION = room_mission()
#: The drives here read the ultrasonic at once (no ping queue), so the filter expects no lag.
PARAMS = LocalizationParams(range=RangeNoise(lag_s=0.0))


def test_tracks_a_robot_with_bias() -> None:
    """Round the room with a 1.5 degree compass bias the error stays within about a lattice step."""
    b = MISSION.bearings
    f = HistogramFilter(
        MISSION.grid.blocked, CELL, [b.forward, b.right, b.backward, b.left], MISSION.ticks_per_cell / CELL
    )
    f.reset(6.0, 0.0, 0.0)
    errors = []
    for fr in drive(MISSION, LOOP, SimRobotConfig(compass_bias_deg=1.5)):
        f.update(fr.t, fr.ticks, fr.heading, fr.range_cm)
        est = f.estimate()
        errors.append(math.hypot(est.row - fr.truth[0], est.col - fr.truth[1]) * CELL)
    assert np.median(errors) < 8.0
    assert max(errors) < 30.0
