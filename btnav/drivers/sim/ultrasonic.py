"""The simulated HC-SR04: pings over a 15 deg cone, read the way gpiozero's DistanceSensor reads them.

- **A ping** measures the distance from the robot's centre (minus ``sensor_offset_cm``) to the nearest
  blocked boundary or map edge over rays spread evenly across the cone (enough rays that no cell fits
  between two within range; 3 for 2 ft cells), plus Gaussian noise of ``range_noise_cm``, growing by
  ``range_far_noise_cm_per_m`` per metre beyond 100 cm. A ray meeting a wall at less than
  ``range_grazing_deg`` hears no echo from it. A person (a moving obstacle) echoes with probability
  ``person_echo_p`` per ping; otherwise the ping reads what is behind them. A ping that hears nothing
  (nothing in range, every echo lost, or ``range_dropout``) reads ``RANGE_MAX_CM``, as gpiozero clamps
  the HC-SR04's 38 ms "no echo" pulse to its ``max_distance``; nothing reads closer than ``range_min_cm``.
- **Timing.** With ``range_ping_s`` the sensor pings on its own every ``range_ping_s`` from the start and a
  read is the median of the last ``range_median_of`` pings (gpiozero: a ping every 60 ms, the median of
  its queue), so a new obstacle shows up late; without it every read is a fresh ping (one uniform and one
  normal drawn, plus one uniform for the people when ``person_echo_p`` < 1) and the median is over the
  pings of the last reads.
- **Faults.** None is never a distance: it only comes from a ``none`` or ``dead`` fault (a sensor whose
  echo line never moves: unplugged, no 5 V), or ``error`` raises.
"""

from __future__ import annotations

import math
from collections import deque

from btnav.drivers.sim.faults import INF, NEVER, FaultWindows
from btnav.drivers.sim.noise import Noise
from btnav.drivers.sim.obstacles import Crowd
from btnav.formats.mission import Mission
from btnav.formats.scenario import SimRobotConfig
from btnav.planning.raycast import cast, cone_distance, cone_offsets

#: Longest distance the simulated ultrasonic sensor reports (HC-SR04: 4 m; btnav's driver: max_distance 4 m).
RANGE_MAX_CM = 400.0
#: Beyond this distance the noise grows (the paper: readings beyond 100 cm were not accurate).
RANGE_TRUSTED_CM = 100.0

_DEG = math.pi / 180.0


class Ultrasonic:
    """Pings and readings of the simulated ultrasonic sensor (the world hands it the pose)."""

    def __init__(
        self,
        mission: Mission,
        robot: SimRobotConfig,
        crowd: Crowd,
        noise: Noise,
        faults: FaultWindows,
        sensor_offset_cm: float = 0.0,
        start_s: float = 0.0,
    ) -> None:
        self._crowd = crowd
        self._noise = noise
        self._faults = faults
        self._cs = float(mission.cell_size_cm)
        self._noise_cm = float(robot.range_noise_cm)
        self._far_per_cm = float(robot.range_far_noise_cm_per_m) / 100.0
        self._dropout = float(robot.range_dropout)
        self._min_cm = float(robot.range_min_cm)
        self._grazing_sin = math.sin(float(robot.range_grazing_deg) * _DEG)
        self._person_p = float(robot.person_echo_p)
        self._offset = float(sensor_offset_cm)
        self._limit = RANGE_MAX_CM + self._offset
        self._rays = cone_offsets(mission.robot.ultrasonic_cone_deg, self._cs, RANGE_MAX_CM)
        self._key: tuple[float, float, float, int, bool] | None = None
        self._hit = INF
        self.period_s = float(robot.range_ping_s)
        self._t0 = float(start_s)
        self.next_t = self._t0 if self.period_s else INF
        self._k = 0
        self._queue: deque[float] = deque(maxlen=int(robot.range_median_of))
        self._last: object = NEVER

    def true_range_cm(self, x: float, y: float, theta: float, people: bool = True) -> float:
        """Distance from (x, y) to the nearest echoing surface in the cone (INF: none in range); ``people``
        False sees through the moving obstacles."""
        crowd = self._crowd
        key = (x, y, theta, crowd.version if people else -1, people)
        if key == self._key:
            return self._hit
        solid = crowd.solid if people else crowd.static
        if self._grazing_sin > 0.0:
            hit = self._cone_with_grazing(solid, x, y, theta)
        else:
            hit = cone_distance(solid, crowd.rows, crowd.cols, self._cs, x, y, theta, self._rays, self._limit)
        self._key, self._hit = key, hit
        return hit

    def _cone_with_grazing(self, solid: list[bool], x: float, y: float, theta: float) -> float:
        """The nearest hit over the cone's rays, leaving out rays that meet their wall at a grazing angle."""
        cs, rows, cols = self._cs, self._crowd.rows, self._crowd.cols
        best, hit = self._limit, INF
        for off in self._rays:
            phi = theta + off
            d = cast(solid, rows, cols, cs, x, y, phi, best)
            if d < hit:
                a = phi * _DEG
                dx, dy = math.sin(a), -math.cos(a)
                hx = (x + d * dx) / cs
                on_vertical = abs(hx - round(hx)) < 1e-9 * max(1.0, abs(hx))
                hy = (y + d * dy) / cs
                on_horizontal = abs(hy - round(hy)) < 1e-9 * max(1.0, abs(hy))
                # sine of the angle between the ray and the wall it meets (a corner: the squarer of the two)
                s = max(abs(dx) if on_vertical else 0.0, abs(dy) if on_horizontal else 0.0)
                if s >= self._grazing_sin:
                    hit = best = d
        return hit

    def ping(self, x: float, y: float, theta: float) -> float:
        """One ping from the pose (x, y, theta): a distance in cm, ``RANGE_MAX_CM`` when nothing echoes."""
        u = self._noise.uniform()
        z = self._noise.normal()
        people = True
        if self._person_p < 1.0:
            people = self._noise.uniform() < self._person_p or not self._crowd.occupied
        d = self.true_range_cm(x, y, theta, people)
        if d == INF or u < self._dropout:
            return RANGE_MAX_CM
        sd = self._noise_cm
        if self._far_per_cm and d > RANGE_TRUSTED_CM:
            sd += self._far_per_cm * (d - RANGE_TRUSTED_CM)
        v = d - self._offset + sd * z
        return RANGE_MAX_CM if v > RANGE_MAX_CM else max(v, self._min_cm)

    def scheduled_ping(self, x: float, y: float, theta: float) -> None:
        """The sensor pings on its own now; the next ping is one period later."""
        self._queue.append(self.ping(x, y, theta))
        self._k += 1
        self.next_t = self._t0 + self._k * self.period_s

    def read(self, t: float, x: float, y: float, theta: float) -> float | None:
        """A reading at time ``t``: the median of the last pings (a fresh one first without a ping rate), under
        the faults."""
        if not self.period_s:
            self._queue.append(self.ping(x, y, theta))
        q = sorted(self._queue)
        n = len(q)
        v: float | None = q[n // 2] if n % 2 else 0.5 * (q[n // 2 - 1] + q[n // 2])
        out, self._last = self._faults.apply(t, v, self._last)
        return out
