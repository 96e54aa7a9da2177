"""Where the robot is on its map, from encoders, compass and ultrasonic: pure numpy, no tree, no files.

``ParticleFilter`` is the localizer the robot uses (chosen by measurement over a histogram filter; see
docs/localization.md). It takes a grid (True = blocked), the cell size, the four measured bearings and
the ticks per cm, and reports a :class:`PoseEstimate` in cell units.
"""

from btnav.localization.estimate import PoseEstimate
from btnav.localization.params import CompassNoise, FilterParams, LocalizationParams, MotionNoise, RangeNoise
from btnav.localization.particles import ParticleFilter
from btnav.localization.ranges import RangeTable

__all__ = [
    "CompassNoise",
    "FilterParams",
    "LocalizationParams",
    "MotionNoise",
    "ParticleFilter",
    "PoseEstimate",
    "RangeNoise",
    "RangeTable",
]
