"""The simulated drive: motor PWM -> wheel speeds -> body motion, in closed form between events.

- **Wheels.** A command gives each wheel a target rim speed: forward ``speed_cm_s * f(pwm)`` on both, or
  steering with the motion's ``curve`` in [-1, 1] (gpiozero's ``Robot.forward(curve_left/curve_right)``):
  above 0 the right wheel gets ``pwm * (1 - curve)``, below 0 the left one ``pwm * (1 + curve)``;
  ``right`` / ``left`` rotate in place, the left wheel forward (backward) and the right one backward
  (forward) at the rim speed of ``turn_rate_deg_s * f(pwm)``. ``f`` is the dead band: 0 up to
  ``dead_band_pwm``, then linear up to 1 at PWM 1.0 (``f(pwm) = pwm`` without a dead band).
- **Acceleration.** Each wheel's speed follows its target at ``accel_cm_s2`` at most (at once when 0), so a
  stop rolls on and a turn coasts past its target. Speeds are linear in time between events, which are
  the ends of ramps and the moments a ramping wheel passes through zero.
- **Gain mismatch** (``drift_cm_per_m``): the left and right wheels turn ``1 +- m / 2`` times their
  target, the side drawn from the seed. A straight run then curves with the constant curvature
  ``m / track``; ``m`` is set so that a 50 cm run ends ``drift_cm_per_m / 2`` cm off the line, as the paper
  measured it (3-8 cm after 47-51.5 cm). The encoders count each wheel's own travel, so the outer wheel
  counts more, and the compass sees the veer.
- **Slip and spread.** The body moves ``1 - encoder_slip`` of the wheels' travel (driving and turning);
  each forward drive also draws a factor ``1 + drive_spread * z`` (z a standard normal within +-3) for the
  travel along the track.
- **Creep** (``turn_creep_cm``): while the wheels turn opposite ways the centre also slides
  ``turn_creep_cm`` per 90 deg turned, perpendicular to the heading at the start of the turn, to a side
  drawn for each turn.

While both wheel speeds stay proportional (every start, stop, drive, turn and turn reversal) the body
follows an exact circular arc whose length is quadratic in time. Only a direct change between driving
and turning (no stop between) mixes the two, and is integrated in short pieces of ``BLEND_S``.
"""

from __future__ import annotations

import math

import numpy as np

from btnav.formats.scenario import SimRobotConfig
from btnav.motion import Motion

INF = math.inf
DEG = math.pi / 180.0
#: The run length over which ``drift_cm_per_m`` is defined: the paper's forward test (47-51.5 cm).
DRIFT_RUN_CM = 50.0
#: Longest piece when the wheel speeds change unequally (a direct drive <-> turn change).
BLEND_S = 0.01


def drift_curvature(drift_cm_per_m: float) -> float:
    """Path curvature (rad/cm) of a run that ends ``drift_cm_per_m * DRIFT_RUN_CM / 100`` cm off the line."""
    target = drift_cm_per_m / 100.0  # (1 - cos(phi)) / phi, phi = curvature * run
    if target <= 0.0:
        return 0.0
    lo, hi = 0.0, 2.33  # (1 - cos phi) / phi rises on [0, 2.33] up to 0.72
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if (1.0 - math.cos(mid)) / mid < target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi) / DRIFT_RUN_CM


class Drive:
    """Two wheels and the floor. Speeds ``w_l``, ``w_r`` (rim cm/s before the gains) hold at time ``t``."""

    def __init__(self, robot: SimRobotConfig, track_width_cm: float, side: float, rng: np.random.Generator) -> None:
        self.track = float(track_width_cm)
        self.speed = float(robot.speed_cm_s)
        self.turn_rim = 0.5 * self.track * float(robot.turn_rate_deg_s) * DEG
        self.dead_band = float(robot.dead_band_pwm)
        self.accel = float(robot.accel_cm_s2) or INF
        m = drift_curvature(float(robot.drift_cm_per_m)) * self.track
        self.gain_l = 1.0 + side * 0.5 * m
        self.gain_r = 1.0 - side * 0.5 * m
        self.slip = 1.0 - float(robot.encoder_slip)
        self.spread = float(robot.drive_spread)
        self.creep_per_rad = float(robot.turn_creep_cm) / (0.5 * math.pi)
        self.rng = rng
        self.along = self.slip  # body travel per wheel travel along the track, this drive
        self.creep_x = self.creep_y = 0.0  # creep in cm per radian turned, this turn
        self.motion_action = "stop"
        self.pwm = 0.0  # the PWM the motors are given (for the compass's motor offset)
        self.t = 0.0
        self.w_l = self.w_r = 0.0
        self.a_l = self.a_r = 0.0
        self.target_l = self.target_r = 0.0
        self.end_l = self.end_r = INF
        self.next_t = INF
        self.moving = False
        self.proportional = True

    # -- commands -----------------------------------------------------------------------------------

    def _level(self, pwm: float) -> float:
        db = self.dead_band
        return 0.0 if pwm <= db else (pwm - db) / (1.0 - db)

    def command(self, motion: Motion, t: float, theta_deg: float) -> None:
        """Give the motors ``motion`` at time ``t`` (the robot heading ``theta_deg``)."""
        self.sync(t)
        action = motion.action
        pwm = float(motion.pwm)
        if action == "forward" and self.motion_action != "forward" and self.spread > 0.0:
            z = min(max(float(self.rng.standard_normal()), -3.0), 3.0)
            self.along = self.slip * (1.0 + self.spread * z)
        if action in ("left", "right") and self.motion_action not in ("left", "right") and self.creep_per_rad:
            side = 1.0 if self.rng.random() < 0.5 else -1.0
            a = theta_deg * DEG
            self.creep_x = side * self.creep_per_rad * math.cos(a)
            self.creep_y = side * self.creep_per_rad * math.sin(a)
        self.motion_action = action
        if action == "forward":
            curve = min(max(float(getattr(motion, "curve", 0.0)), -1.0), 1.0)
            left, right = (pwm, pwm * (1.0 - curve)) if curve >= 0.0 else (pwm * (1.0 + curve), pwm)
            self.target_l, self.target_r = self.speed * self._level(left), self.speed * self._level(right)
            pwm = 0.5 * (left + right)
        elif action in ("left", "right"):
            w = self.turn_rim * self._level(pwm)
            if action == "left":
                w = -w
            self.target_l, self.target_r = w, -w
        else:
            self.target_l = self.target_r = 0.0
        self.pwm = pwm if action != "stop" else 0.0
        self._ramp()

    def halt(self, t: float) -> None:
        """Stop both wheels dead at time ``t`` (the robot hit something)."""
        self.t = t
        self.motion_action = "stop"
        self.pwm = 0.0
        self.w_l = self.w_r = self.target_l = self.target_r = 0.0
        self._ramp()

    def _ramp(self) -> None:
        """Accelerations and ramp ends toward the targets, from the speeds at ``self.t``."""
        self.w_l, self.a_l, self.end_l = self._one(self.w_l, self.target_l)
        self.w_r, self.a_r, self.end_r = self._one(self.w_r, self.target_r)
        self._phase()

    def _one(self, w: float, target: float) -> tuple[float, float, float]:
        """(speed now, acceleration, ramp end) of one wheel heading for ``target``."""
        if w == target or self.accel == INF:
            return target, 0.0, INF
        return w, (self.accel if target > w else -self.accel), self.t + abs(target - w) / self.accel

    def _phase(self) -> None:
        """The next change of phase (a ramp end or a wheel passing zero) and whether speeds stay proportional."""
        nxt = min(self.end_l, self.end_r)
        for w, a in ((self.w_l, self.a_l), (self.w_r, self.a_r)):
            if a != 0.0 and w * a < 0.0:
                nxt = min(nxt, self.t - w / a)
        self.next_t = nxt
        self.moving = self.w_l != 0.0 or self.w_r != 0.0 or self.a_l != 0.0 or self.a_r != 0.0
        self.proportional = self.w_l * self.a_r == self.w_r * self.a_l

    # -- time -----------------------------------------------------------------------------------------

    def sync(self, t: float) -> None:
        """Bring the speeds to time ``t`` (within the current phase)."""
        dt = t - self.t
        if dt > 0.0:
            if self.a_l != 0.0:
                self.w_l = self.target_l if t >= self.end_l else self.w_l + self.a_l * dt
            if self.a_r != 0.0:
                self.w_r = self.target_r if t >= self.end_r else self.w_r + self.a_r * dt
            self.t = t

    def phase_end(self, t: float) -> None:
        """At a phase change: finished ramps hold their target exactly; a wheel passing zero is zero."""
        self.sync(t)
        tiny = 1e-9 * self.speed
        if t >= self.end_l:
            self.w_l, self.a_l, self.end_l = self.target_l, 0.0, INF
        elif abs(self.w_l) < tiny:
            self.w_l = 0.0
        if t >= self.end_r:
            self.w_r, self.a_r, self.end_r = self.target_r, 0.0, INF
        elif abs(self.w_r) < tiny:
            self.w_r = 0.0
        self._phase()

    def travel(self, dt: float) -> tuple[float, float]:
        """Each wheel's signed travel (cm, with its gain) over the next ``dt`` seconds of this phase."""
        if self.a_l == 0.0 and self.a_r == 0.0:
            return self.gain_l * self.w_l * dt, self.gain_r * self.w_r * dt
        h = 0.5 * dt * dt
        return self.gain_l * (self.w_l * dt + self.a_l * h), self.gain_r * (self.w_r * dt + self.a_r * h)

    def time_of(self, dt: float, fraction: float) -> float:
        """Seconds into the next ``dt`` at which the wheels have done ``fraction`` of that piece's travel."""
        if abs(self.w_l) + abs(self.a_l) >= abs(self.w_r) + abs(self.a_r):
            w, a = self.w_l, self.a_l
        else:
            w, a = self.w_r, self.a_r
        if a == 0.0 or not self.proportional:
            return fraction * dt
        if w < 0.0 or (w == 0.0 and a < 0.0):  # the same on the forward side
            w, a = -w, -a
        s = fraction * (w * dt + 0.5 * a * dt * dt)  # solve w tau + a tau^2 / 2 = s on [0, dt]
        root = math.sqrt(max(w * w + 2.0 * a * s, 0.0))
        tau = 2.0 * s / (w + root) if w + root > 0.0 else 0.0
        return min(max(tau, 0.0), dt)

    def body(self, dl: float, dr: float) -> tuple[float, float, float, float]:
        """Body motion from the wheels' travel: (arc length cm, turn rad clockwise, creep x cm, creep y cm)."""
        s = self.along * 0.5 * (dl + dr)
        phi = self.slip * (dl - dr) / self.track
        if self.creep_per_rad and dl * dr < 0.0:
            k = abs(phi)
            return s, phi, self.creep_x * k, self.creep_y * k
        return s, phi, 0.0, 0.0
