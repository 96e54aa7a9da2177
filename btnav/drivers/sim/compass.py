"""The simulated compass: the true heading through the mission's bearings, disturbed as a real one is.

A sample's bearing is the true heading mapped piecewise-linearly through the four measured bearings,
plus ``compass_bias_deg``, the floor's field offset at the robot's position (:mod:`.field`),
``compass_motor_deg`` times the PWM the motors are given, and Gaussian noise (one normal per sample).
With ``compass_rate_hz`` the part samples on its own at that rate from the start, and every read returns
the last sample (a reading lags by up to one period, as an HMC5883L at 15 Hz under a 20 Hz loop does);
without it every read is a fresh sample.

**Raw magnetometer** (``read_raw``, for ``btnav calibrate compass``): the sample's bearing ``b`` as a
horizontal field ``(FIELD_LSB cos b, FIELD_LSB sin b)``, each axis multiplied by ``compass_soft_iron``
then shifted by ``compass_hard_iron``, rounded to whole LSB, z = ``FIELD_Z_LSB``. When the scenario sets
either, the heading is read through that distorted field and the mission's ``drivers.compass``
offsets and scales (as the Pi drivers do), so an uncalibrated mission reads wrong headings and a
calibrated one reads right.
"""

from __future__ import annotations

import math

from btnav.angles import bearing_gaps, heading_from_field
from btnav.drivers.sim.faults import INF, NEVER, FaultWindows
from btnav.drivers.sim.field import MagneticField
from btnav.drivers.sim.noise import Noise
from btnav.formats.mission import Mission
from btnav.formats.scenario import SimRobotConfig

#: Horizontal strength of the simulated raw magnetometer field (Earth's ~0.28 G at 1090 LSB/G), and its z.
FIELD_LSB = 300.0
FIELD_Z_LSB = -300

_DEG = math.pi / 180.0


class CompassModel:
    """Samples and readings of the simulated compass (the world hands it the pose and the motor PWM)."""

    def __init__(
        self,
        mission: Mission,
        robot: SimRobotConfig,
        noise: Noise,
        field: MagneticField | None,
        faults: FaultWindows,
        start_s: float = 0.0,
    ) -> None:
        b = mission.bearings
        anchors = [b.forward, b.right, b.backward, b.left]
        gaps = bearing_gaps(anchors)
        if gaps is None:
            raise ValueError(
                f"bearings forward {b.forward}, right {b.right}, backward {b.backward}, left {b.left} "
                "are not in clockwise order"
            )
        # bearing = anchor[k] + (theta - 90 k) * slope[k] on quarter k of the true circle
        self._anchors = [float(a) for a in anchors]
        self._slopes = [g / 90.0 for g in gaps]
        self._bias = float(robot.compass_bias_deg)
        self._noise_deg = float(robot.compass_noise_deg)
        self._motor_deg = float(robot.compass_motor_deg)
        self._noise = noise
        self._field = field
        self._faults = faults
        self._hard_iron = (float(robot.compass_hard_iron[0]), float(robot.compass_hard_iron[1]))
        self._soft_iron = (float(robot.compass_soft_iron[0]), float(robot.compass_soft_iron[1]))
        self._distorted = self._hard_iron != (0.0, 0.0) or self._soft_iron != (1.0, 1.0)
        self.offsets = tuple(float(v) for v in mission.drivers.compass.offsets)
        self.scales = tuple(float(v) for v in mission.drivers.compass.scales)
        rate = float(robot.compass_rate_hz)
        self.period_s = 1.0 / rate if rate > 0 else 0.0
        self._t0 = float(start_s)
        self.next_t = self._t0 if self.period_s else INF
        self._k = 0
        self._held = 0.0
        self._last: object = NEVER
        self._last_raw: object = NEVER

    def true_bearing(self, theta_deg: float) -> float:
        """The compass bearing of the true heading ``theta_deg``, before any disturbance."""
        k = int(theta_deg * (1.0 / 90.0))
        if k > 3:
            k = 3
        return (self._anchors[k] + (theta_deg - 90.0 * k) * self._slopes[k]) % 360.0

    def _bearing(self, x: float, y: float, theta: float, pwm: float) -> float:
        """One disturbed bearing at the pose (x, y, theta) with the motors at ``pwm``: one normal drawn."""
        z = self._noise.normal()
        v = self.true_bearing(theta) + self._bias
        if self._field is not None:
            v += self._field.offset_deg(x, y)
        if self._motor_deg:
            v += self._motor_deg * pwm
        return v + self._noise_deg * z

    def sample(self, x: float, y: float, theta: float, pwm: float) -> None:
        """The part takes its scheduled sample now; the next one is one period later."""
        self._held = self._bearing(x, y, theta, pwm)
        self._k += 1
        self.next_t = self._t0 + self._k * self.period_s

    def _current(self, x: float, y: float, theta: float, pwm: float) -> float:
        return self._held if self.period_s else self._bearing(x, y, theta, pwm)

    def read(self, t: float, x: float, y: float, theta: float, pwm: float) -> float | None:
        """A heading reading in [0, 360) at time ``t``, under the compass's faults."""
        v = self._current(x, y, theta, pwm) % 360.0
        if self._distorted:
            rx, ry, _ = self.raw_field(v)
            v = heading_from_field(rx, ry, offsets=self.offsets, scales=self.scales)
        if v >= 360.0:
            v = 0.0
        out, self._last = self._faults.apply(t, v, self._last)
        return out

    def raw_field(self, bearing_deg: float) -> tuple[int, int, int]:
        """The raw (x, y, z) field in LSB at compass bearing ``bearing_deg``, distorted as the scenario says."""
        a = bearing_deg * _DEG
        x = round(FIELD_LSB * math.cos(a) * self._soft_iron[0] + self._hard_iron[0])
        y = round(FIELD_LSB * math.sin(a) * self._soft_iron[1] + self._hard_iron[1])
        return (x, y, FIELD_Z_LSB)

    def read_raw(self, t: float, x: float, y: float, theta: float, pwm: float) -> tuple[int, int, int] | None:
        """A raw magnetometer reading at time ``t``, under the compass's faults."""
        v: tuple[int, int, int] | None = self.raw_field(self._current(x, y, theta, pwm))
        out, self._last_raw = self._faults.apply(t, v, self._last_raw)
        return out
