"""Monte Carlo localization (Dellaert, Fox, Burgard and Thrun 1999; Nav2's AMCL): the belief as particles.

Each particle is a pose (x, y in cm; theta, the true map heading) plus what the robot cannot know in
advance: the compass's offset (the floor's steel bends the field from place to place), the offset the
motors' current adds per unit of PWM, and the odometry scale of the current drive (body travel per wheel
travel: slip, and a tyre that grips differently each time the robot sets off). Every tick:

1. **Motion.** The wheels' travel since the last tick moves each particle along the mean of its old and
   new heading by the distance times its scale. The wheels' turn is exact in the long run but jumps by
   a whole count (3.8 degrees on the paper's robot) from tick to tick, and an edge may be missed or
   counted twice: that uncertainty is held as a variance until the next compass reading. The compass
   offset takes an Ornstein-Uhlenbeck walk over the distance driven (the field changes along the floor,
   about a mean of 0); a new drive from a stop draws a new scale about what earlier drives taught.
2. **Compass.** A fresh reading is compared with the bearing of each particle's heading (as it was when
   the sample was taken) plus its offsets. With the wheels' turn as the prior and the reading as the
   likelihood, both Gaussian in the heading, the posterior is a Kalman step per particle: each heading
   moves toward the reading by the gain and the weight is the reading's likelihood under the prior
   (the optimal proposal), so readings pull the belief without starving it of particles.
3. **Ultrasonic.** A reading against the range the static map predicts (the lazy range table) under the
   beam model, once the robot has moved ``update_min_cm`` or turned ``update_min_deg`` since the last one
   (standing still, every ``still_update_s``): readings of one wall from one pose are not new evidence. A
   particle inside a wall is all but dropped. Readings at the sensor's reach are left out (a lost echo,
   nothing in range: as evidence they carried the belief off more often than they helped).
4. **Resampling** (systematic, low variance) when the effective sample size falls below
   ``resample_ess``, to a count chosen by KLD sampling (Fox 2003): ``n_min`` while the belief is tight.

Recovery is not automatic: with one beam a single odd reading (a person) can make a stray particle look
best. Instead ``fit`` (the short-over-long average of how well readings fit, readings nearer than the map
left out as they may be people) tells the robot when to stop, ``spread`` and sweep.

The state is one (6, n) array so that means, resampling and copies are one numpy call each; the noise
comes from a pool of normals drawn once, read at a random offset each tick. A tick where nothing moved
and no reading is new costs nothing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from btnav.localization.beam import BeamModel
from btnav.localization.bearings import BearingMap
from btnav.localization.estimate import PoseEstimate
from btnav.localization.odometry import WheelOdometry
from btnav.localization.params import LocalizationParams
from btnav.localization.ranges import RangeTable
from btnav.localization.timing import ReadingAge
from btnav.planning.raycast import cone_offsets

_DEG = math.pi / 180.0
#: Weight kept by a particle whose centre is inside a wall (not 0: the weights must never all vanish).
_IN_WALL = 1e-6
_EDGE_CM = 1e-3
_POOL = 1 << 16
#: How quickly the smoothed turn rate (for the compass's lag) follows the wheels, per tick.
_RATE_GAIN = 0.3
#: Ticks without a fresh compass reading after which the heading's uncertainty goes into the particles.
_STALE_TICKS = 4
#: The robot-wide scale's spread shrinks by this much with each drive (what the drives teach), to a floor.
_SCALE_LEARN, _SCALE_SD_FLOOR = 0.8, 0.01
X, Y, TH, B, K, M = range(6)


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
    """A particle filter over (x, y, theta, compass offset, odometry scale, motor offset) on a grid map."""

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
        self.table = table or RangeTable(
            self.blocked,
            self.cell_cm,
            cone_offsets(cone_deg, self.cell_cm, p.range.reach_cm),
            reach_cm=p.range.reach_cm,
            sub=p.filter.sub,
            bins=p.filter.bins,
            capacity=p.filter.table_cells,
            grazing_deg=p.range.grazing_deg,
        )
        self.beam = BeamModel(p.range)
        self._far_cm = p.range.reach_cm - p.range.max_width_cm
        self.odometry = WheelOdometry(ticks_per_cm, p.motion.track_cm)
        self.compass_age = ReadingAge()
        self.range_age = ReadingAge(p.range.median_of)
        self.rng = np.random.default_rng(seed)
        self._pool = self.rng.standard_normal(_POOL)
        m, c = p.motion, p.compass
        self._count_deg = math.degrees(1.0 / ticks_per_cm / m.track_cm)  # one count of wheel difference
        self._quantum_var = (m.quantum_share * self._count_deg) ** 2
        self._miscount_var = self._count_deg**2 * m.count_error_rate * ticks_per_cm  # per cm of wheel travel
        self._turn_var = m.turn_frac**2 * 90.0  # per degree turned: a quarter turn is off by turn_frac of it
        self._compass_var = c.sd_deg**2
        self._compass_floor = c.outlier / (1.0 - c.outlier) * c.sd_deg * math.sqrt(2.0 * math.pi) / 360.0
        self._roughen = np.array([0.3, 0.3, 0.1, 0.05, 0.001, 0.05])  # x, y cm; theta, b deg; k; motor deg
        self.s = np.zeros((6, 0))
        self.w = np.zeros(0)
        self.w_slow = self.w_fast = 0.0
        self.readings = 0  #: range readings used so far
        self.explained_last = 1.0  #: share of the last used range reading that the map explains
        self.expected_last = (math.inf, 0.0)  #: (mean, sd) of the map's range for the last used reading
        self._last_heading: float | None = None
        self._heading_var = 0.0  # variance of every particle's heading since the last compass reading
        self._since_range = (math.inf, math.inf)  # cm driven, degrees turned since the last range update
        self._last_range_s = -math.inf
        self._rate = 0.0  # smoothed wheel turn, degrees per second
        self._last_s: float | None = None
        self._stale = 0  # ticks of motion since the last fresh compass reading
        self._forward = False
        self._scale = m.scale_mean  # what the drives so far say the robot's scale is
        self._scale_sd = m.scale_sd
        self._cached: PoseEstimate | None = None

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

    def reset(self, row: float, col: float, theta_deg: float, *, sd_cm: float = 3.0, sd_deg: float = 3.0) -> None:
        """Believe the robot stands at (row, col) facing ``theta_deg``, give or take the spreads."""
        p = self.params
        n = p.filter.n_min
        z = self.rng.standard_normal((6, n))
        s = np.empty((6, n))
        s[X] = (col + 0.5) * self.cell_cm + sd_cm * z[0]
        s[Y] = (row + 0.5) * self.cell_cm + sd_cm * z[1]
        s[TH] = wrap360(theta_deg + sd_deg * z[2])
        s[B] = p.compass.bias_sd_deg * z[3]
        s[K] = self._scale + self._scale_sd * z[4]
        s[M] = p.compass.motor_sd_deg * z[5]
        self._clamp(s)
        self._set(s)
        self.w_slow = self.w_fast = 0.0
        self._heading_var = 0.0

    def spread(self, radius_cells: float | None = None) -> None:
        """Redraw the belief over ``radius_cells`` (default ``recovery_radius_cells``) around the estimate,
        headings from the last compass reading: relocalisation, before a sweep."""
        f = self.params.filter
        radius = f.recovery_radius_cells if radius_cells is None else radius_cells
        self._set(self._draw(f.n_max, self.estimate(), radius))
        self.w_slow = self.w_fast = 0.0

    def estimate(self) -> PoseEstimate:
        """The weighted mean pose and its spread (sd along the worst axis), in cell units."""
        if self._cached is not None:
            return self._cached
        s, w = self.s, self.w
        ref = float(s[TH, int(np.argmax(w))])
        dth = s[TH] - ref
        dth -= 360.0 * np.floor(dth * (1.0 / 360.0) + 0.5)  # headings relative to the heaviest particle
        m = s @ w
        mth = float(dth @ w)
        d = s[:2] - m[:2, None]
        cov = (d * w) @ d.T
        sxx, syy, sxy = float(cov[0, 0]), float(cov[1, 1]), float(cov[0, 1])
        worst = 0.5 * (sxx + syy) + math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
        db = s[B] - m[B]
        fit = self.w_fast / self.w_slow if self.w_slow > 0 else 1.0
        self._cached = PoseEstimate(
            row=float(m[Y]) / self.cell_cm - 0.5,
            col=float(m[X]) / self.cell_cm - 0.5,
            theta_deg=(ref + mth) % 360.0,
            sd_cm=math.sqrt(max(worst, 0.0)),
            theta_sd_deg=math.sqrt(max(float((dth * dth) @ w) - mth * mth, 0.0)),
            bias_deg=float(m[B]),
            bias_sd_deg=math.sqrt(max(float((db * db) @ w), 0.0)),
            scale=float(m[K]),
            fit=min(fit, 1.0),
            cov_cm2=(syy, sxx, sxy),
        )
        return self._cached

    def explained(self, range_cm: float) -> float:
        """Probability that the static map explains ``range_cm`` read now (a position fix, not an obstacle)."""
        return self.ahead(range_cm)[1]

    def ahead(self, range_cm: float) -> tuple[float, float]:
        """(the map's mean range ahead now, probability that it explains ``range_cm``): one table lookup."""
        e, nearest, jump, w = self._expected(0.0)
        hit, other, _ = self.beam.terms(e, nearest, jump, range_cm)
        norm = float(w.sum())
        total = float(w @ (hit + other))
        mean = float(w @ e) / norm if norm > 0 else math.inf
        return mean, (float(w @ hit) / total if total > 0 else 0.0)

    def expected_range(self) -> tuple[float, float]:
        """(mean, sd) of the range the static map predicts ahead now, over the belief."""
        e, _, _, w = self._expected(0.0)
        norm = float(w.sum())
        if norm <= 0.0:
            return math.inf, 0.0
        mean = float(w @ e) / norm
        return mean, math.sqrt(max(float(w @ ((e - mean) ** 2)) / norm, 0.0))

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
        self._forward = forward
        dl, dr = self.odometry.step(now_s, ticks)
        dth = math.degrees((dl - dr) / self.params.motion.track_cm)
        tick_s = now_s - self._last_s if self._last_s is not None else 0.0
        if tick_s > 0.0:
            self._rate += _RATE_GAIN * (dth / tick_s - self._rate)
        self._last_s = now_s
        moving = bool(dl or dr)
        new_heading = self.compass_age.observe(heading_deg, tick_s, moving)
        in_reach = range_cm if range_cm is not None and range_cm < self._far_cm else None  # not clamped
        new_range = self.range_age.observe(in_reach, tick_s, moving)
        changed = False
        if moving:
            self._move(dl, dr, dth)
            self._stale += 1
            changed = True
        if new_heading and heading_deg is not None:
            self._compass(heading_deg, pwm)
            self._last_heading = heading_deg
            self._stale = 0
            changed = True
        elif self._stale >= _STALE_TICKS and self._heading_var > 0.0:  # no compass: the headings spread
            self.s[TH] += math.sqrt(self._heading_var) * self._normals(1, self.s.shape[1])[0]
            self._heading_var = 0.0
        f = self.params.filter
        driven = self._since_range[0] + 0.5 * abs(dl + dr)
        turned = self._since_range[1] + abs(dth)
        self._since_range = (driven, turned)
        if (
            new_range
            and range_cm is not None
            and (
                driven >= f.update_min_cm or turned >= f.update_min_deg or now_s - self._last_range_s >= f.still_update_s
            )
        ):
            self._range(range_cm)
            self._last_range_s = now_s
            self._since_range = (0.0, 0.0)
            changed = True
        if not changed:
            return
        w = self.w
        total = float(w.sum())
        if not (total > 0.0 and math.isfinite(total)):
            w = np.full(w.size, 1.0 / w.size)
        else:
            w *= 1.0 / total
        self.w = w
        if float(w @ w) * f.resample_ess * w.size > 1.0:
            self._resample()
        self._cached = None

    def _new_drive(self) -> None:
        """A drive from a stop or a turn: what the last drives taught about the scale, and a fresh draw for
        this one's own slip (the paper's robot drove 47-51.5 cm for each 50 cm asked)."""
        m = self.params.motion
        s = self.s
        if not s.shape[1]:
            return
        self._scale += (1.0 - _SCALE_LEARN) * (float(s[K] @ self.w) - self._scale)
        self._scale_sd = max(_SCALE_SD_FLOOR, _SCALE_LEARN * self._scale_sd)
        s[K] = self._scale + math.hypot(self._scale_sd, m.drive_sd) * self._normals(1, s.shape[1])[0]

    def _move(self, dl: float, dr: float, dth: float) -> None:
        """Drive and turn each particle by the wheels' travel (times its scale) along the mean of its old
        and new heading; the compass offset takes its walk; the heading's uncertainty grows."""
        m = self.params.motion
        c = self.params.compass
        s = self.s
        ds = 0.5 * (dl + dr)
        n = s.shape[1]
        z = self._normals(4, n)
        wheel_cm = abs(dl) + abs(dr)
        self._heading_var += self._miscount_var * wheel_cm + self._turn_var * abs(dth) + self._quantum_var
        if ds:
            mid = (s[TH] + 0.5 * dth) * _DEG
            dist = ds * s[K] + (m.along_frac * abs(ds)) * z[0]
            s[X] += dist * np.sin(mid)
            s[Y] -= dist * np.cos(mid)
        quarters = abs(dth) / 90.0
        if dl * dr < 0.0:  # turning in place: the body creeps sideways
            creep = m.creep_cm_per_turn * math.sqrt(quarters)
            s[X] += creep * z[1]
            s[Y] += creep * z[2]
        s[TH] += dth
        # The offset wanders about 0 as the field does (an Ornstein-Uhlenbeck walk over the distance: spread
        # bias_sd_deg, correlation bias_length_m), so a run of odd readings cannot carry it off for good.
        pull = min(abs(ds) * 0.01 / c.bias_length_m, 1.0)
        walk = math.sqrt(c.bias_sd_deg**2 * 2.0 * pull + c.bias_turn_deg**2 * quarters)
        if pull:
            s[B] *= 1.0 - pull
        s[B] += walk * z[3]
        self._clamp(s)

    def _compass(self, heading_deg: float, pwm: float) -> None:
        """A Kalman step of every particle's heading toward a fresh compass reading, weighted by how likely
        the reading was: the residual against the bearing of the heading when the sample was taken, plus
        the particle's offsets; a reading far from the whole belief resets the headings instead (the
        wheels lost the turn: lifted, stuck, spun by hand)."""
        c = self.params.compass
        s = self.s
        lag = self._rate * self.compass_age.age_s  # degrees turned since the sample was taken
        r = heading_deg - self.bearings.bearing(s[TH] - lag) - s[B] - pwm * s[M] + 180.0
        r -= 360.0 * np.floor(r * (1.0 / 360.0))
        r -= 180.0
        slope = self.bearings.slope(float(s[TH] @ self.w) if self.w.size else 0.0)
        if abs(float(self.w @ r)) > c.reset_deg:
            s[TH] += r / slope + c.sd_deg * self._normals(1, r.size)[0]
            self._heading_var = 0.0
            return
        prior = self._heading_var * slope * slope
        held = (self._rate * self.compass_age.age_sd_s) ** 2  # a held sample's age while turning
        noise = self._compass_var + held
        total = prior + noise
        gain = prior / total / slope
        if gain > 0.0:
            s[TH] += gain * r
            s[TH] += math.sqrt(self._heading_var * noise / total) * self._normals(1, r.size)[0]
        self.w *= np.exp((-0.5 / total) * (r * r)) + self._compass_floor
        self._heading_var = 0.0

    def _expected(self, lag_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The map's range, its nearest wall and its table uncertainty per particle, for a reading ``lag_s``
        old, and the weights (0 where the table had no time to fill that entry this tick)."""
        driven, turned = self.odometry.since(lag_s)
        s = self.s
        x, y, th = s[X], s[Y], s[TH]
        if driven or turned:
            rad = th * _DEG
            x = np.minimum(np.maximum(x - driven * np.sin(rad), _EDGE_CM), self._max_x)
            y = np.minimum(np.maximum(y + driven * np.cos(rad), _EDGE_CM), self._max_y)
            th = th - turned
        e, nearest, jump, valid = self.table.expected(x, y, wrap360(th), self.params.filter.fill_budget_rays)
        return e, nearest, jump, self.w if valid is None else np.where(valid, self.w, 0.0)

    def _range(self, range_cm: float) -> None:
        f = self.params.filter
        e, nearest, jump, w = self._expected(self.range_age.age_s)
        if w is not self.w and not w.any():
            return
        hit, other, peak = self.beam.terms(e, nearest, jump, range_cm)
        like = hit + other
        like[e <= 0.0] *= _IN_WALL  # a particle inside a wall
        total = float(w @ like)
        self.explained_last = float(w @ hit) / total if total > 0 else 0.0
        norm = 1.0 / float(w.sum())
        mean = float(w @ e) * norm
        self.expected_last = (mean, math.sqrt(max(float(w @ ((e - mean) ** 2)) * norm, 0.0)))
        if range_cm >= mean - 2.0 * self.expected_last[1] - self.params.range.sd_cm:
            # How well the reading fits, as a share of a perfect hit; a reading nearer than the map says
            # could be a person and says nothing about being lost, so it is left out.
            fit = float(w @ (like / (peak + other))) * norm
            self.w_slow = fit if self.w_slow == 0.0 else self.w_slow + f.alpha_slow * (fit - self.w_slow)
            self.w_fast = fit if self.w_fast == 0.0 else self.w_fast + f.alpha_fast * (fit - self.w_fast)
        if w is not self.w:  # entries the table could not fill this tick: neither evidence for nor against
            like = np.where(w > 0.0, like, total * norm)
        self.w = self.w * like
        self.readings += 1

    # -- resampling --------------------------------------------------------------------------------

    def _resample(self) -> None:
        f = self.params.filter
        s, w = self.s, self.w
        th = wrap360(s[TH])
        key = (
            (s[X] * (1.0 / f.kld_bin_cm)).astype(np.int64) * 1_000_003
            + (s[Y] * (1.0 / f.kld_bin_cm)).astype(np.int64) * 1_009
            + (th * (1.0 / f.kld_bin_deg)).astype(np.int64)
        )
        key.sort()
        bins = int(np.count_nonzero(key[1:] != key[:-1])) + 1
        n = min(max(kld_count(bins, f.kld_err, f.kld_z), f.n_min), f.n_max)
        positions = (self.rng.random() + np.arange(n)) * (1.0 / n)
        idx = np.searchsorted(np.cumsum(w), positions)
        np.minimum(idx, w.size - 1, out=idx)
        new = s[:, idx]
        new += self._roughen[:, None] * self._normals(6, n)  # copies drift apart: the cloud never collapses
        new[TH] = wrap360(new[TH])
        self._clamp(new)
        self._set(new)

    def _set(self, s: np.ndarray) -> None:
        self.s = s
        self.w = np.full(s.shape[1], 1.0 / s.shape[1])
        self._cached = None

    def _draw(self, n: int, est: PoseEstimate, radius_cells: float) -> np.ndarray:
        """``n`` particles on free floor within ``radius_cells`` of ``est``, headings from the compass."""
        cs = self.cell_cm
        r = radius_cells * cs
        cx, cy = (est.col + 0.5) * cs, (est.row + 0.5) * cs
        out = np.empty((6, n))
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
        sd = self.params.compass.sd_deg
        out[B] = self.s[B, pick] + sd * self.rng.standard_normal(n)
        out[K] = self.s[K, pick]
        out[M] = self.s[M, pick]
        if self._last_heading is not None:
            out[TH] = np.asarray(self.bearings.theta(self._last_heading - out[B])) + sd * self.rng.standard_normal(n)
        else:
            out[TH] = est.theta_deg + 10.0 * self.rng.standard_normal(n)
        out[TH] = wrap360(out[TH])
        return out

    def _clamp(self, s: np.ndarray) -> None:
        """Keep every particle on the map (in place): the range table is only defined there."""
        np.minimum(np.maximum(s[X], _EDGE_CM, out=s[X]), self._max_x, out=s[X])
        np.minimum(np.maximum(s[Y], _EDGE_CM, out=s[Y]), self._max_y, out=s[Y])
