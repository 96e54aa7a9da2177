"""The robot's heading from the wheels and the compass: a two-state Kalman filter, pure Python.

The wheels' turn between ticks is exact in the long run but jumps by a whole encoder count (3.8 degrees on
the paper's robot: 20 slots, a 15 cm track) from tick to tick, and an edge may be missed or counted twice;
the compass reads every 67 ms the bearing of the true heading plus an offset (the floor's field, a bias)
plus, while the motors run, an offset proportional to their PWM. The filter's state is the map heading
and that motor offset per unit PWM; the floor's offset is not in it: nothing but the ultrasonic can tell
it from the heading, so the particle filter carries its uncertainty (each particle's own heading error)
and hands back what the ultrasonic taught (:meth:`HeadingFilter.shift`).

Because the heading is one state shared by every particle, the encoders' errors (which are the same for
all of them) are corrected once, here, and never make particles look more or less likely than others.
"""

from __future__ import annotations

import math

from btnav.localization.bearings import BearingMap


def wrap180(a: float) -> float:
    """An angle difference into [-180, 180)."""
    return (a + 180.0) % 360.0 - 180.0


class HeadingFilter:
    """The map heading ``theta`` (degrees, clockwise from map-forward) and the compass's offset per unit PWM
    ``motor``, with their covariance; ``bias`` is the floor's offset the filter reads the compass through."""

    def __init__(self, bearings: BearingMap, motor_sd_deg: float, compass_sd_deg: float) -> None:
        self.bearings = bearings
        self.theta = 0.0
        self.motor = 0.0
        self.bias = 0.0
        self.p_tt = 0.0
        self.p_tm = 0.0
        self.p_mm = motor_sd_deg**2
        self.r = compass_sd_deg**2
        self.started = False

    def start(self, theta_deg: float, sd_deg: float) -> None:
        """Believe the heading ``theta_deg`` give or take ``sd_deg``, until the compass says more."""
        self.theta = theta_deg % 360.0
        self.p_tt = sd_deg**2
        self.p_tm = 0.0
        self.started = True

    def predict(self, turn_deg: float, var_deg2: float) -> None:
        """The wheels turned the robot ``turn_deg`` (clockwise), with that much more uncertainty."""
        self.theta = (self.theta + turn_deg) % 360.0
        self.p_tt += var_deg2

    def correct(self, heading_deg: float, pwm: float, lag_deg: float, extra_var: float) -> float:
        """A fresh compass reading taken ``lag_deg`` of turn ago, with the motors at ``pwm``; ``extra_var`` is
        what a held sample's age adds to its noise. Returns the innovation (bearing degrees)."""
        slope = self.bearings.slope(self.theta)
        predicted = float(self.bearings.bearing(self.theta - lag_deg)) + self.bias + pwm * self.motor
        nu = wrap180(heading_deg - predicted)
        # h = [slope, pwm]: the reading moves by slope per degree of heading and by pwm per degree of offset
        ht = slope * self.p_tt + pwm * self.p_tm
        hm = slope * self.p_tm + pwm * self.p_mm
        s = slope * ht + pwm * hm + self.r + extra_var
        kt, km = ht / s, hm / s
        self.theta = (self.theta + kt * nu) % 360.0
        self.motor += km * nu
        self.p_tt -= kt * ht
        self.p_tm -= kt * hm
        self.p_mm -= km * hm
        return nu

    def set(self, theta_deg: float) -> None:
        """The compass's heading without the wheels' memory (the wheels lost the turn: lifted, stuck)."""
        self.theta = theta_deg % 360.0

    def shift(self, d_theta_deg: float) -> None:
        """The ultrasonic says the heading is ``d_theta_deg`` more than believed: the floor's offset here is
        that much less (in bearing degrees), and the heading follows."""
        self.theta = (self.theta + d_theta_deg) % 360.0
        self.bias -= d_theta_deg * self.bearings.slope(self.theta)

    def relax(self, share: float) -> None:
        """The floor's offset learned here fades toward 0 by ``share`` as the robot drives on (the field
        changes along the floor); the heading read through it moves with it."""
        if share:
            d_bias = -share * self.bias
            self.bias += d_bias
            self.theta = (self.theta - d_bias / self.bearings.slope(self.theta)) % 360.0

    @property
    def theta_sd_deg(self) -> float:
        """The heading's spread given the compass as it reads (the floor's offset aside)."""
        return math.sqrt(max(self.p_tt, 0.0))
