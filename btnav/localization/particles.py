"""Monte Carlo localization (Dellaert, Fox, Burgard and Thrun 1999; Nav2's AMCL): the position as particles.

The heading is one estimate shared by every particle (:class:`~btnav.localization.heading.HeadingFilter`:
the wheels' turn and the compass, read through the floor's offset as far as it is known). What the compass
cannot say is how wrong that offset is here: steel bends the field from place to place. So each particle
carries its own heading error ``psi`` (an Ornstein-Uhlenbeck walk over the distance driven, spread and
correlation length of a floor's field; the spread learned from how far the compass and the wheels disagree
over each drive, :class:`~btnav.localization.field.FieldSpread`) besides its position and the odometry
scale of the current drive (body travel per wheel travel: slip, and a tyre that grips differently each time
the robot sets off).
Every tick:

1. **Heading.** The wheels' turn, then a fresh compass reading, correct the shared heading.
2. **Motion.** The wheels' travel moves each particle along the mean of the old and new heading plus its
   own error, by the distance times its scale; the errors take their walk. A new drive from a stop draws
   a new scale about what earlier drives taught.
3. **Ultrasonic.** A reading against the interval the static map predicts (the lazy range table) under the
   beam model, once the robot has moved ``update_min_cm`` or turned ``update_min_deg`` since the last one
   (standing still, every ``still_update_s``): readings of one wall from one pose are not new evidence. A
   particle inside a wall is all but dropped. Readings at the sensor's reach are left out (a lost echo,
   nothing in range: as evidence they carried the belief off more often than they helped). What the
   reading says about the heading errors goes back into the shared heading (their weighted mean).
4. **Resampling** (systematic, low variance) when the effective sample size falls below
   ``resample_ess``, to a count chosen by KLD sampling (Fox 2003): ``n_min`` while the belief is tight.

Only the ultrasonic weighs particles, so a tick without a reading never resamples, and particles keep
what they hold about the scale and the heading error instead of losing it to the resampling's chance.

Recovery is not automatic: with one beam a single odd reading (a person) can make a stray particle look
best. Instead ``fit`` (the short-over-long average of how well readings fit, readings nearer than the map
left out as they may be people) tells the robot when to stop, ``spread`` and sweep.

The state is one (4, n) array so that means, resampling and copies are one numpy call each; the noise
comes from a pool of normals drawn once, read at a random offset each tick. A tick where nothing moved
and no reading is new costs a few microseconds.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from btnav.localization.beam import BeamModel
from btnav.localization.bearings import BearingMap
from btnav.localization.estimate import PoseEstimate
from btnav.localization.field import FieldSpread
from btnav.localization.heading import HeadingFilter, wrap180
from btnav.localization.odometry import WheelOdometry
from btnav.localization.params import LocalizationParams
from btnav.localization.ranges import RangeTable
from btnav.localization.rays import cast_faces
from btnav.localization.timing import ReadingAge
from btnav.planning.raycast import cone_offsets

_DEG = math.pi / 180.0
#: Weight kept by a particle whose centre is inside a wall (not 0: the weights must never all vanish).
_IN_WALL = 1e-6
_EDGE_CM = 1e-3
_POOL = 1 << 16
#: How quickly the smoothed turn rate (for the compass's lag) follows the wheels, per tick.
_RATE_GAIN = 0.3
#: The robot-wide scale's spread never falls below this (what the drives teach it is never exact).
_SCALE_SD_FLOOR = 0.01
#: A drive whose scale the readings narrowed (its spread under this share of what it was drawn with)
#: teaches the robot-wide scale ...
_DRIVE_TAUGHT = 0.7
#: ... and one they pinned down (under this share) also how much drives differ: its deviation from the
#: robot-wide scale, averaged at this rate ...
_DRIVE_PINNED, _DRIVE_LEARN = 0.5, 0.3
#: ... and kept between these spreads (a robot whose drives agree still slips a little; none slips wildly).
_DRIVE_SD_MIN, _DRIVE_SD_MAX = 0.01, 0.10
X, Y, PSI, K = range(4)
#: The belief itself and the eight beliefs one cell off (rows, columns), for the alias check.
_NEIGHBOURS = np.array([(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)], dtype=float)


def kld_count(bins: int, err: float, z: float) -> int:
    """Particles enough that, with probability given by the quantile ``z``, the sample is within KL
    distance ``err`` of a belief spread over ``bins`` histogram bins (Fox 2003, Wilson-Hilferty)."""
    if bins <= 1:
        return 1
    k = bins - 1
    a = 2.0 / (9.0 * k)
    return int(math.ceil(k / (2.0 * err) * (1.0 - a + math.sqrt(a) * z) ** 3))


def wrap360(a: np.ndarray) -> np.ndarray:
    """Angles into [0, 360) (cheaper than ``%`` on arrays)."""
    return a - 360.0 * np.floor(a * (1.0 / 360.0))


class ParticleFilter:
    """A particle filter over (x, y, heading error, odometry scale) on a grid map, with a shared heading."""

    def __init__(
        self,
        blocked: np.ndarray,
        cell_cm: float,
        bearings: Sequence[float],
        ticks_per_cm: float,
        params: LocalizationParams | None = None,
        *,
        cone_deg: float = 15.0,
        seed: int = 0,
        table: RangeTable | None = None,
    ) -> None:
        self.params = p = params if params is not None else LocalizationParams()
        self.blocked = np.asarray(blocked, dtype=bool)
        self.rows, self.cols = self.blocked.shape
        self.cell_cm = float(cell_cm)
        self._max_x = self.cols * self.cell_cm - _EDGE_CM
        self._max_y = self.rows * self.cell_cm - _EDGE_CM
        self.bearings = BearingMap(bearings)
        self._cone = np.array(cone_offsets(cone_deg, self.cell_cm, p.range.reach_cm))
        self.table = table or RangeTable(
            self.blocked,
            self.cell_cm,
            self._cone.tolist(),
            reach_cm=p.range.reach_cm,
            sub=p.filter.sub,
            bins=p.filter.bins,
            capacity=p.filter.table_cells,
            grazing_deg=p.range.grazing_deg,
        )
        self.beam = BeamModel(p.range)
        self._far_cm = p.range.reach_cm - p.range.max_width_cm
        self.odometry = WheelOdometry(ticks_per_cm, p.motion.track_cm)
        self.heading = HeadingFilter(self.bearings, p.compass.motor_sd_deg, p.compass.sd_deg)
        self.field = FieldSpread(p.compass.bias_sd_deg, 100.0 * p.compass.bias_length_m, p.compass.sd_deg)
        self.compass_age = ReadingAge()
        self.range_age = ReadingAge(p.range.median_of)
        self.rng = np.random.default_rng(seed)
        self._pool = self.rng.standard_normal(_POOL)
        m, c = p.motion, p.compass
        count_deg = math.degrees(1.0 / ticks_per_cm / m.track_cm)  # one count of wheel difference
        self._quantum_var = (m.quantum_share * count_deg) ** 2
        self._miscount_var = count_deg**2 * m.count_error_rate * ticks_per_cm  # per cm of wheel travel
        self._turn_var = m.turn_frac**2 * 90.0  # per degree turned: a quarter turn is off by turn_frac of it
        self._outlier_deg = math.sqrt(c.sd_deg**2 + self._quantum_var) * 4.0
        self._roughen = np.array([0.3, 0.3, 0.05, 0.001])  # x, y cm; psi deg; k
        self.s = np.zeros((4, 0))
        self.w = np.zeros(0)
        self.w_slow = self.w_fast = 0.0
        self.readings = 0  #: range readings used so far
        self.explained_last = 1.0  #: share of the last used range reading that the map explains
        self.nearest_last = math.inf  #: the nearest wall the map put in the cone for the last used reading
        #: how wide the interval the map predicted for it was (cm; narrow: a wall met squarely)
        self.width_last = math.inf
        #: whether the map contradicted it: not nearer than the map (no person makes a reading longer), and not
        #: explained either
        self.contradicted_last = False
        self._start_sd_deg = 0.0
        self._last_heading: float | None = None
        self._since_range = (math.inf, math.inf)  # cm driven, degrees turned since the last range update
        self._last_range_s = -math.inf
        self._rate = 0.0  # smoothed wheel turn, degrees per second
        self._last_s: float | None = None
        self._forward = False
        self._scale = m.scale_mean  # what the drives so far say the robot's scale is
        self._scale_sd = m.scale_sd
        self._drive_var = m.drive_sd**2  # how much one drive's scale differs from the robot's, learned
        self._drawn_var = 0.0  # the spread the current drive's scale was drawn with
        self._cached: PoseEstimate | None = None
        #: how far the robot has driven (cm, turns in place not counted): what a reading's age is told in
        self.travel_cm = 0.0
        # The last readings weighed, with the believed pose each was read from (x, y, heading, range, 1 where
        # the map did not explain it, travel_cm then), for the alias check and the edge check; how many were
        # recorded since the belief was set; each one's log-likelihood from the believed pose and the eight one
        # cell off, once computed.
        window = max(*p.filter.alias_windows, p.filter.edge_readings)
        self._recent = np.zeros((6, window))
        self._recorded = 0
        self._scores = np.zeros((_NEIGHBOURS.shape[0], window))
        self._scored = np.zeros(window, dtype=bool)
        # Where the belief was last spread (x, y cm): the sweep there had every particle's say, and what it
        # settled on stands against the alias check until the robot is alias_quiet_cells away.
        self._quiet_at: tuple[float, float] | None = None
        #: (rows, columns) by which a belief one cell off explains the recent readings far better than this
        #: one (the robot was carried, or its odometry slipped a cell): None until the check finds one
        self.aliased: tuple[int, int] | None = None

    @property
    def n(self) -> int:
        """How many particles there are now."""
        return int(self.w.size)

    def _normals(self, rows: int, n: int) -> np.ndarray:
        """``rows`` x ``n`` standard normals from the pool (a random window of it)."""
        size = rows * n
        start = int(self.rng.integers(0, _POOL - size)) if size < _POOL else 0
        return self._pool[start : start + size].reshape(rows, n)

    # -- the belief ------------------------------------------------------------------------------

    def reset(self, row: float, col: float, theta_deg: float, *, sd_cm: float = 3.0, sd_deg: float = 2.0) -> None:
        """Believe the robot stands at (row, col) facing ``theta_deg``, give or take the spreads (the first
        compass reading then weighs the facing against the compass's offset)."""
        p = self.params
        n = p.filter.n_min
        z = self.rng.standard_normal((4, n))
        s = np.empty((4, n))
        s[X] = (col + 0.5) * self.cell_cm + sd_cm * z[0]
        s[Y] = (row + 0.5) * self.cell_cm + sd_cm * z[1]
        s[PSI] = 0.0
        s[K] = self._scale + self._scale_sd * z[3]
        self._clamp(s)
        self._set(s)
        self.heading.start(theta_deg, sd_deg)
        self._start_sd_deg = sd_deg
        self._last_heading = None
        self.w_slow = self.w_fast = 0.0
        self._forget_recent()

    def spread(self, radius_cells: float | None = None) -> None:
        """Redraw the belief over ``radius_cells`` (default ``recovery_radius_cells``) around the estimate:
        relocalisation, before a sweep."""
        f = self.params.filter
        radius = f.recovery_radius_cells if radius_cells is None else radius_cells
        est = self.estimate()
        self._set(self._draw(f.n_max, est, radius))
        self.w_slow = self.w_fast = 0.0
        self._forget_recent()
        self._quiet_at = ((est.col + 0.5) * self.cell_cm, (est.row + 0.5) * self.cell_cm)

    def _forget_recent(self) -> None:
        """The recent readings were judged against a belief that is no more: the alias check starts over."""
        self._recorded = 0
        self.aliased = None

    def estimate(self) -> PoseEstimate:
        """The weighted mean pose and its spread (sd along the worst axis), in cell units."""
        if self._cached is not None:
            return self._cached
        s, w = self.s, self.w
        m = s @ w
        d = s[:3] - m[:3, None]
        cov = (d * w) @ d.T
        sxx, syy, sxy = float(cov[0, 0]), float(cov[1, 1]), float(cov[0, 1])
        worst = 0.5 * (sxx + syy) + math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
        h = self.heading
        fit = self.w_fast / self.w_slow if self.w_slow > 0 else 1.0
        psi_var = max(float(cov[2, 2]), 0.0)
        self._cached = PoseEstimate(
            row=float(m[Y]) / self.cell_cm - 0.5,
            col=float(m[X]) / self.cell_cm - 0.5,
            theta_deg=(h.theta + float(m[PSI])) % 360.0,
            sd_cm=math.sqrt(max(worst, 0.0)),
            theta_sd_deg=math.sqrt(h.p_tt + psi_var),
            bias_deg=h.bias - float(m[PSI]) * self.bearings.slope(h.theta),
            bias_sd_deg=math.sqrt(psi_var),
            scale=float(m[K]),
            fit=min(fit, 1.0),
            cov_cm2=(syy, sxx, sxy),
        )
        return self._cached

    def in_reach(self, range_cm: float) -> bool:
        """Whether ``range_cm`` is a reading of something, not the sensor's reach (a lost echo, nothing there)."""
        return range_cm < self._far_cm

    def explained(self, range_cm: float) -> float:
        """Probability that the static map explains ``range_cm`` read now (a position fix, not an obstacle)."""
        return self.ahead(range_cm)[1]

    def ahead(self, range_cm: float) -> tuple[float, float]:
        """(the nearest wall the map puts ahead now, probability that it explains ``range_cm``): one lookup."""
        lo, hi, w = self._expected(0.0)
        hit, other, _ = self.beam.terms(lo, hi, range_cm)
        norm = float(w.sum())
        total = float(w @ (hit + other))
        nearest = float(w @ lo) / norm if norm > 0 else math.inf
        if self._too_near(range_cm, nearest):
            return nearest, 0.0
        return nearest, (float(w @ hit) / total if total > 0 else 0.0)

    def _too_near(self, range_cm: float, nearest_cm: float) -> bool:
        """Whether ``range_cm`` is nearer than the walls the belief puts ahead (``nearest_cm`` on average) by
        more than the reading's noise and the belief's own spread along the beam can explain: a person or a
        bag, most likely, which the map does not explain (see :meth:`_range`)."""
        return range_cm < nearest_cm - 2.0 * (self.beam.spread_cm(range_cm) + self._sd_along_cm())

    # -- one tick --------------------------------------------------------------------------------

    def update(
        self,
        now_s: float,
        ticks: tuple[int, int] | None,
        heading_deg: float | None,
        range_cm: float | None,
        pwm: float = 0.0,
        forward: bool = False,
    ) -> None:
        """Fold in one tick's readings (None: unreadable this tick). ``pwm``: the duty cycle the motors ran
        at since the last tick (a compass near the motors reads off by an amount the filter learns);
        ``forward``: they drove forward (a drive that starts from a stop or a turn slips its own way)."""
        if forward and not self._forward:
            self._new_drive()
        elif self._forward and not forward:
            self.field.end_drive()
        self._forward = forward
        dl, dr = self.odometry.step(now_s, ticks)
        self.travel_cm += abs(0.5 * (dl + dr))
        dth = math.degrees((dl - dr) / self.params.motion.track_cm)
        tick_s = now_s - self._last_s if self._last_s is not None else 0.0
        if tick_s > 0.0:
            self._rate += _RATE_GAIN * (dth / tick_s - self._rate)
        self._last_s = now_s
        moving = bool(dl or dr)
        new_heading = self.compass_age.observe(heading_deg, tick_s, moving)
        in_reach = range_cm if range_cm is not None and self.in_reach(range_cm) else None  # not clamped
        new_range = self.range_age.observe(in_reach, tick_s, moving)
        h = self.heading
        before = h.theta
        if moving:
            wheel_cm = abs(dl) + abs(dr)
            h.predict(dth, self._miscount_var * wheel_cm + self._quantum_var + self._turn_var * abs(dth))
        if new_heading and heading_deg is not None:
            self._compass(heading_deg, pwm)
        if moving or h.theta != before:
            self._move(dl, dr, before, h.theta)
        f = self.params.filter
        driven = self._since_range[0] + 0.5 * abs(dl + dr)
        turned = self._since_range[1] + abs(dth)
        self._since_range = (driven, turned)
        if (
            new_range
            and range_cm is not None
            and (
                driven >= f.update_min_cm
                or turned >= f.update_min_deg
                or now_s - self._last_range_s >= f.still_update_s
            )
        ):
            self._range(range_cm)
            self._last_range_s = now_s
            self._since_range = (0.0, 0.0)
            self._normalise()
            if self._recorded >= f.alias_windows[0] and self._recorded % f.alias_every == 0:
                self._check_alias()

    def _new_drive(self) -> None:
        """A drive from a stop or a turn: what the last drive taught about the scale (the robot's, and how
        much one drive differs from it), and a fresh draw for this one's own slip (the paper's robot drove
        47-51.5 cm for each 50 cm asked)."""
        s = self.s
        if not s.shape[1]:
            return
        k_mean = float(s[K] @ self.w)
        k_var = float(((s[K] - k_mean) ** 2) @ self.w)
        if self._drawn_var and k_var < _DRIVE_TAUGHT * self._drawn_var:
            # What the readings alone said about the drive's scale: the posterior over the prior it was
            # drawn with (Gaussian division), a measurement of the robot's scale plus the drive's own slip.
            info = 1.0 / k_var - 1.0 / self._drawn_var
            seen = (k_mean / k_var - self._scale / self._drawn_var) / info
            seen_var = 1.0 / info
            scale_var = self._scale_sd**2
            innovation = seen - self._scale
            gain = scale_var / (scale_var + self._drive_var + seen_var)
            self._scale += gain * innovation
            self._scale_sd = max(_SCALE_SD_FLOOR, math.sqrt((1.0 - gain) * scale_var))
            if k_var < _DRIVE_PINNED * self._drawn_var:
                # E[innovation^2] = robot var + drive var + measurement var: what the drive's own spread was.
                drive_var = innovation**2 - scale_var - seen_var
                self._drive_var += _DRIVE_LEARN * (drive_var - self._drive_var)
                self._drive_var = min(max(self._drive_var, _DRIVE_SD_MIN**2), _DRIVE_SD_MAX**2)
        self._drawn_var = self._scale_sd**2 + self._drive_var
        s[K] = self._scale + math.sqrt(self._drawn_var) * self._normals(1, s.shape[1])[0]
        self._cached = None

    def _compass(self, heading_deg: float, pwm: float) -> None:
        """A fresh compass reading into the shared heading: the first one weighs the facing the robot was
        given against the compass's offset; one far from the belief (the wheels lost the turn: lifted,
        stuck, spun by hand) is taken as it is."""
        h, c = self.heading, self.params.compass
        age = self.compass_age
        if self._last_heading is None:
            read = float(self.bearings.theta(heading_deg - pwm * h.motor))
            share = c.bias_sd_deg**2 / (c.bias_sd_deg**2 + self._start_sd_deg**2)
            off = wrap180(h.theta - read)
            h.set(read + share * off)
            h.bias = -share * off * self.bearings.slope(read)
            h.p_tt = c.sd_deg**2  # one reading's noise: the next ones average it out
            self.s[PSI] = math.sqrt(share) * self._start_sd_deg * self._normals(1, self.s.shape[1])[0]
        else:
            if self._forward:
                read = float(self.bearings.theta(heading_deg - pwm * h.motor))
                wheels = self.odometry.turned_deg - self._rate * age.age_s  # when the reading was taken
                self.field.observe(read, wheels, self.odometry.driven_cm)
            nu = h.correct(heading_deg, pwm, self._rate * age.age_s, (self._rate * age.age_sd_s) ** 2)
            if abs(nu) > c.reset_deg and abs(nu) > self._outlier_deg:
                h.set(float(self.bearings.theta(heading_deg - h.bias - pwm * h.motor)))
        self._last_heading = heading_deg
        self._cached = None

    def _move(self, dl: float, dr: float, before_deg: float, after_deg: float) -> None:
        """Drive each particle by the wheels' travel (times its scale) along the mean of the shared heading's
        old and new value plus its own error; the errors take their walk (an Ornstein-Uhlenbeck walk over
        the distance: the field's spread and correlation length), the body creeps while turning in place."""
        m, c = self.params.motion, self.params.compass
        s = self.s
        ds = 0.5 * (dl + dr)
        z = self._normals(4, s.shape[1])
        if ds:
            mid = (before_deg + 0.5 * wrap180(after_deg - before_deg)) * _DEG
            a = mid + s[PSI] * _DEG
            dist = ds * s[K] + (m.along_frac * abs(ds)) * z[0]
            s[X] += dist * np.sin(a)
            s[Y] -= dist * np.cos(a)
        turned = abs(math.degrees((dl - dr) / m.track_cm))
        if dl * dr < 0.0:  # turning in place: the body creeps sideways
            creep = m.creep_cm_per_turn * math.sqrt(turned / 90.0)
            s[X] += creep * z[1]
            s[Y] += creep * z[2]
        pull = min(abs(ds) * 0.01 / c.bias_length_m, 1.0)
        walk = math.sqrt(self.field.sd_deg**2 * 2.0 * pull + c.bias_turn_deg**2 * turned / 90.0)
        if walk:
            if pull:
                s[PSI] *= 1.0 - pull
                self.heading.relax(pull)
            s[PSI] += walk * z[3]
        self._clamp(s)
        self._cached = None

    def _expected(self, lag_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The interval the map predicts per particle for a reading ``lag_s`` old, and the weights (0 where the
        table had no time to fill that entry this tick)."""
        driven, turned = self.odometry.since(lag_s)
        s = self.s
        th = s[PSI] + (self.heading.theta - turned)
        x, y = s[X], s[Y]
        if driven:
            rad = th * _DEG
            x = np.minimum(np.maximum(x - driven * np.sin(rad), _EDGE_CM), self._max_x)
            y = np.minimum(np.maximum(y + driven * np.cos(rad), _EDGE_CM), self._max_y)
        f = self.params.filter
        wide = self.n > 2 * f.n_min  # KLD sampling says the belief is wide: a relocalisation needs the table
        budget = f.fill_budget_spread_rays if wide else f.fill_budget_rays
        lo, hi, valid = self.table.expected(x, y, wrap360(th), budget)
        return lo, hi, self.w if valid is None else np.where(valid, self.w, 0.0)

    def _range(self, range_cm: float) -> None:
        f = self.params.filter
        lo, hi, w = self._expected(self.range_age.age_s)
        if w is not self.w and not w.any():
            return
        hit, other, peak = self.beam.terms(lo, hi, range_cm)
        like = hit + other
        like[hi <= 0.0] *= _IN_WALL  # a particle inside a wall
        total = float(w @ like)
        self.explained_last = float(w @ hit) / total if total > 0 else 0.0
        norm = 1.0 / float(w.sum())
        nearest = float(w @ lo) * norm
        self.nearest_last = nearest
        self.width_last = float(w @ (hi - lo)) * norm
        self.readings += 1
        too_near = self._too_near(range_cm, nearest)
        # Unexplained and nearer than the walls the map puts ahead: something the map lacks (a person, a
        # box), even where the far reading's noise leaves it short of too near; only a longer one contradicts.
        unexpected = self.explained_last < 0.5 and range_cm < nearest
        self.contradicted_last = self.explained_last < 0.5 and not unexpected
        self._record(range_cm, too_near or self.explained_last < 0.5)
        if too_near:
            # Weighed, such a reading pulls the belief (and the heading) to wherever a wall grazes the cone
            # that near, and the person is then "explained"; so it weighs nothing here, and the behaviours
            # judge it as an obstacle. A belief spread along the beam (a wall it may be nearer to than it
            # thinks) still takes it.
            self.explained_last = 0.0
            return
        if not unexpected:  # how well the reading fits, as a share of a perfect hit (a box is no misfit)
            fit = float(w @ (like / (peak + other))) * norm
            self.w_slow = fit if self.w_slow == 0.0 else self.w_slow + f.alpha_slow * (fit - self.w_slow)
            self.w_fast = fit if self.w_fast == 0.0 else self.w_fast + f.alpha_fast * (fit - self.w_fast)
        if w is not self.w:  # entries the table could not fill this tick: neither evidence for nor against
            like = np.where(w > 0.0, like, total * norm)
        self.w = self.w * like

    def _record(self, range_cm: float, unexplained: bool) -> None:
        """Keep a reading with the believed pose it was read from (the weights sum to 1 here), for the alias
        check and the edge check."""
        s, w = self.s, self.w
        k = self._recorded % self._recent.shape[1]
        self._scored[k] = False
        self._recent[:, k] = (
            float(s[X] @ w),
            float(s[Y] @ w),
            self.heading.theta + float(s[PSI] @ w),
            range_cm,
            float(unexplained),
            self.travel_cm,
        )
        self._recorded += 1

    def _check_alias(self) -> None:
        """Weigh the recent readings, from the poses believed when each was read, against the same poses one
        cell off in each of the eight directions (the likelihood of each belief under the beam model, each
        reading's cone cast once: the range table holds only the cells the particles are in). A belief
        carried a cell off by a kidnap or a slip sees walls nearer than it thinks, takes them for people and
        never corrects itself: only the readings as a whole can say. Sets ``aliased`` when a neighbour
        explains the newest ``alias_windows`` readings (any of those counts: the readings before a kidnap
        speak for the old belief) better by ``alias_nats`` (a person explains a bearing or two; the map a
        cell off must explain most of them). Only while the map left some of them unexplained
        (``alias_unexplained``), the belief is tight (a wide one holds its neighbours), and the robot is not
        near where the belief was last spread: an unmapped wall may explain the readings as well as the map a
        cell off, and the sweep after the spread settled it (checked again there, three sweeps in a row ended
        "lost" on the ideal robot)."""
        f = self.params.filter
        if self._quiet_at is not None:
            est = self.estimate()
            x, y = (est.col + 0.5) * self.cell_cm, (est.row + 0.5) * self.cell_cm
            if math.hypot(x - self._quiet_at[0], y - self._quiet_at[1]) < f.alias_quiet_cells * self.cell_cm:
                return
            self._quiet_at = None
        size = self._recent.shape[1]
        n = min(self._recorded, max(f.alias_windows))
        newest = (self._recorded - 1 - np.arange(n)) % size  # ring positions, newest first
        if self._recent[4, newest].sum() < f.alias_unexplained or self.estimate().sd_cm > f.alias_sd_cm:
            return
        todo = newest[~self._scored[newest]]
        if todo.size:
            self._scores[:, todo] = self._shifted_scores(self._recent[:, todo], _NEIGHBOURS)
            self._scored[todo] = True
        gain = np.cumsum(self._scores[1:, newest] - self._scores[0, newest], axis=1)  # (shift, window length)
        for length in f.alias_windows:
            if length <= n and gain[:, length - 1].max() >= f.alias_nats:
                best = int(np.argmax(gain[:, length - 1])) + 1
                self.aliased = (int(_NEIGHBOURS[best, 0]), int(_NEIGHBOURS[best, 1]))
                return

    def edge_nats(self, row: int, col: int, margin_cells: float, within_cm: float) -> tuple[float, float]:
        """How much better (nats) the readings of the last ``within_cm`` of driving fit the belief than the same
        belief moved just outside cell (``row``, ``col``), ``margin_cells`` past its edge, along rows and along
        columns (the worse of the two sides of each axis): whether they rule out the robot being next door."""
        return self.edge_nats_within(row, col, margin_cells, (within_cm,))[0]

    def edge_nats_within(
        self, row: int, col: int, margin_cells: float, windows_cm: Sequence[float]
    ) -> list[tuple[float, float]]:
        """:meth:`edge_nats` over each of ``windows_cm`` of driving, the readings cast once for all."""
        size = self._recent.shape[1]
        newest = (self._recorded - 1 - np.arange(min(self._recorded, self.params.filter.edge_readings))) % size
        back = self.travel_cm - self._recent[5, newest]  # how far the robot drove since each was read
        kept = back <= max(windows_cm)
        newest, back = newest[kept], back[kept]
        if newest.size == 0:
            return [(0.0, 0.0) for _ in windows_cm]
        est = self.estimate()
        edge = 0.5 + margin_cells
        shifts = np.array(
            [
                (0.0, 0.0),
                (row - edge - est.row, 0.0),
                (row + edge - est.row, 0.0),
                (0.0, col - edge - est.col),
                (0.0, col + edge - est.col),
            ]
        )
        scores = self._shifted_scores(self._recent[:, newest], shifts)
        out = []
        for within in windows_cm:
            total = scores[:, back <= within].sum(axis=1)
            gain = total[0] - total[1:]
            out.append((float(min(gain[0], gain[1])), float(min(gain[2], gain[3]))))
        return out

    def _shifted_scores(self, rec: np.ndarray, shifts: np.ndarray) -> np.ndarray:
        """Log-likelihood of each recorded reading (columns of ``rec``) from its believed pose shifted by each
        of ``shifts`` (rows: rows, columns, in cells); the cone cast as the range table does (every wall in
        it; the nearest that echoes)."""
        r, cs = self.params.range, self.cell_cm
        x = rec[X][None, :] + cs * shifts[:, 1:2]  # (shift, reading)
        y = rec[Y][None, :] + cs * shifts[:, 0:1]
        off_map = (x < 0.0) | (x > self._max_x) | (y < 0.0) | (y > self._max_y)
        shape = (*x.shape, self._cone.size)  # (shift, reading, ray)
        d, square = cast_faces(
            self.blocked,
            cs,
            np.broadcast_to(x[:, :, None], shape),
            np.broadcast_to(y[:, :, None], shape),
            np.broadcast_to(rec[2][None, :, None] + self._cone, shape),
            r.reach_cm,
        )
        d = np.minimum(d, r.reach_cm).reshape(shape)
        echoes = square.reshape(shape) >= math.sin(math.radians(r.grazing_deg))
        lo = d.min(axis=2)
        hi = np.where(echoes, d, r.reach_cm).min(axis=2)
        hit, other, _ = self.beam.terms(lo, hi, rec[3][None, :])
        like = hit + other
        inside = self.blocked[
            np.clip((y * (1.0 / cs)).astype(np.intp), 0, self.rows - 1),
            np.clip((x * (1.0 / cs)).astype(np.intp), 0, self.cols - 1),
        ]
        like[inside | off_map] *= _IN_WALL  # no belief puts the robot inside a wall
        return np.log(like)

    def _sd_along_cm(self) -> float:
        """The spread of the believed position along the heading (cm): how unsure the belief is of the range
        to whatever is ahead."""
        rad = self.heading.theta * _DEG
        d = self.s[X] * math.sin(rad) - self.s[Y] * math.cos(rad)
        mean = float(d @ self.w) / float(self.w.sum())
        return math.sqrt(max(float(((d - mean) ** 2) @ self.w) / float(self.w.sum()), 0.0))

    def _normalise(self) -> None:
        """Weights summing to 1; what they say about the heading errors into the shared heading; resample when
        the sample has run thin."""
        w = self.w
        total = float(w.sum())
        if not (total > 0.0 and math.isfinite(total)):
            w = np.full(w.size, 1.0 / w.size)
        else:
            w *= 1.0 / total
        self.w = w
        mean_psi = float(self.s[PSI] @ w)
        self.s[PSI] -= mean_psi
        self.heading.shift(self.params.compass.learn_share * mean_psi)
        if float(w @ w) * self.params.filter.resample_ess * w.size > 1.0:
            self._resample()
        self._cached = None

    # -- resampling --------------------------------------------------------------------------------

    def _resample(self) -> None:
        f = self.params.filter
        s, w = self.s, self.w
        key = (
            (s[X] * (1.0 / f.kld_bin_cm)).astype(np.int64) * 1_000_003
            + (s[Y] * (1.0 / f.kld_bin_cm)).astype(np.int64) * 1_009
            + np.floor(s[PSI] * (1.0 / f.kld_bin_deg)).astype(np.int64)
        )
        key.sort()
        bins = int(np.count_nonzero(key[1:] != key[:-1])) + 1
        n = min(max(kld_count(bins, f.kld_err, f.kld_z), f.n_min), f.n_max)
        positions = (self.rng.random() + np.arange(n)) * (1.0 / n)
        idx = np.searchsorted(np.cumsum(w), positions)
        np.minimum(idx, w.size - 1, out=idx)
        new = s[:, idx]
        new += self._roughen[:, None] * self._normals(4, n)  # copies drift apart: the cloud never collapses
        self._clamp(new)
        self._set(new)

    def _set(self, s: np.ndarray) -> None:
        self.s = s
        self.w = np.full(s.shape[1], 1.0 / s.shape[1])
        self._cached = None

    def _draw(self, n: int, est: PoseEstimate, radius_cells: float) -> np.ndarray:
        """``n`` particles on free floor within ``radius_cells`` of ``est``; heading errors as wide as the
        floor's field may make them."""
        cs = self.cell_cm
        r = radius_cells * cs
        cx, cy = (est.col + 0.5) * cs, (est.row + 0.5) * cs
        out = np.empty((4, n))
        got = 0
        for _ in range(20):
            x = np.minimum(np.maximum(cx + self.rng.uniform(-r, r, 2 * n), _EDGE_CM), self._max_x)
            y = np.minimum(np.maximum(cy + self.rng.uniform(-r, r, 2 * n), _EDGE_CM), self._max_y)
            free = ~self.blocked[(y * (1.0 / cs)).astype(np.intp), (x * (1.0 / cs)).astype(np.intp)]
            take = min(int(free.sum()), n - got)
            out[X, got : got + take] = x[free][:take]
            out[Y, got : got + take] = y[free][:take]
            got += take
            if got >= n:
                break
        out[X, got:], out[Y, got:] = cx, cy  # nothing free nearby: where the estimate is
        pick = self.rng.choice(self.w.size, n, p=self.w)
        out[PSI] = self.field.sd_deg * self.rng.standard_normal(n)
        out[K] = self.s[K, pick]
        return out

    def _clamp(self, s: np.ndarray) -> None:
        """Keep every particle on the map (in place): the range table is only defined there."""
        np.minimum(np.maximum(s[X], _EDGE_CM, out=s[X]), self._max_x, out=s[X])
        np.minimum(np.maximum(s[Y], _EDGE_CM, out=s[Y]), self._max_y, out=s[Y])
