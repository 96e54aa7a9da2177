"""The simulated robot and world: the default driver set.

``world`` (pose, time, collisions, events), ``kinematics`` (motors, wheels, floor), ``obstacles`` (people),
``compass`` / ``ultrasonic`` / ``encoders`` (the sensor models), ``field`` (the floor's magnetic field),
``faults`` (fault windows, kidnaps), ``noise`` (the seeded random streams), ``drivers`` (the protocol parts).
"""

from btnav.drivers.sim.drivers import SimClock, SimCompass, SimEncoders, SimMotors, SimRangefinder, build_sim_drivers
from btnav.drivers.sim.ultrasonic import RANGE_MAX_CM
from btnav.drivers.sim.world import TRACK_WIDTH_CM, SimWorld

__all__ = [
    "RANGE_MAX_CM",
    "TRACK_WIDTH_CM",
    "SimClock",
    "SimCompass",
    "SimEncoders",
    "SimMotors",
    "SimRangefinder",
    "SimWorld",
    "build_sim_drivers",
]
