"""A histogram (grid) filter over sub-cell positions and the compass bias: the other candidate of issue 13.

The belief is a probability table over a square window of the map, ``window_cells`` cells a side at the
range table's lattice (``sub`` points per cell, 7.6 cm on 2 ft cells), times ``layers`` values of the
compass bias ``step_deg`` apart. The heading is not a dimension: in each bias layer it is the compass
reading through the four bearings less that layer's bias (between readings, turned by the wheels), as in
the particle filter. Every tick:

1. **Motion.** Each layer's displacement along its own heading accumulates, and the layer moves by whole
   lattice steps as it does (a fractional shift every tick would smear the belief by a quarter of a step
   squared per tick: numerical diffusion); it then blurs by the odometry's noise, and the bias layers blur
   into each other by the bias's walk. The estimate adds each layer's displacement not yet applied.
2. **Ultrasonic.** The beam model against the range table at every lattice point and layer heading,
   gated as in the particle filter.
3. **Window.** When the mean drifts more than a cell off the window's centre, the window moves by whole
   cells (belief outside it is lost). ``spread`` makes the belief uniform over free floor near the estimate.

Deterministic (no sampling), but its cost grows with the window's area times the layers, and it cannot
carry an unknown odometry scale: slip must be covered by blur.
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
from btnav.planning.raycast import cone_offsets

_DEG = math.pi / 180.0


def _shift(a: np.ndarray, axis: int, n: int) -> np.ndarray:
    """``a`` moved by ``n`` along ``axis`` (content at i goes to i + n), zero-filled."""
    out = np.zeros_like(a)
    size = a.shape[axis]
    if abs(n) >= size:
        return out
    src = [slice(None)] * a.ndim
    dst = [slice(None)] * a.ndim
    src[axis] = slice(max(-n, 0), size - max(n, 0))
    dst[axis] = slice(max(n, 0), size - max(-n, 0))
    out[tuple(dst)] = a[tuple(src)]
    return out


def _blur(a: np.ndarray, axis: int, var: float) -> np.ndarray:
    """A Gaussian blur of variance ``var`` (in lattice steps squared) along ``axis``, by 3-tap passes."""
    passes = max(1, math.ceil(var / 0.5))
    k = 0.5 * var / passes
    for _ in range(passes):
        a = (1.0 - 2.0 * k) * a + k * (_shift(a, axis, 1) + _shift(a, axis, -1))
    return a


class HistogramFilter:
    """A grid filter over (x, y) at the range table's lattice and a few compass-bias layers."""

    def __init__(
        self,
        blocked: np.ndarray,
        cell_cm: float,
        bearings: Sequence[float],
        ticks_per_cm: float,
        params: LocalizationParams | None = None,
        *,
        cone_deg: float = 15.0,
        window_cells: int = 5,
        layers: int = 9,
        step_deg: float = 1.0,
        table: RangeTable | None = None,
    ) -> None:
        self.params = p = params if params is not None else LocalizationParams()
        self.blocked = np.asarray(blocked, dtype=bool)
        self.rows, self.cols = self.blocked.shape
        self.cell_cm = float(cell_cm)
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
        self.sub = self.table.sub
        self.step_cm = self.cell_cm / self.sub
        self.window = int(window_cells)
        self.biases = (np.arange(layers) - layers // 2) * float(step_deg)
        self.step_deg = float(step_deg)
        self.bearings = BearingMap(bearings)
        self.beam = BeamModel(p.range)
        # A reading at the longest range is left out: a lost echo, a wall met too flat, nothing there, a
        # ping swallowed by a coat; as evidence "nothing within 4 m" it carried the filter off more often
        # than it helped (AMCL's likelihood field drops max-range beams for the same reason).
        self._far_cm = p.range.reach_cm - p.range.max_width_cm
        self.odometry = WheelOdometry(ticks_per_cm, p.motion.track_cm)
        self.origin = (0, 0)
        self.p = np.zeros((layers, self.window * self.sub, self.window * self.sub))
        self.theta = np.zeros(layers)
        self.offset = np.zeros((2, layers))  # (x, y) lattice steps driven but not yet applied, per layer
        self._free = np.zeros_like(self.p[0], dtype=bool)
        self._last_heading: float | None = None
        self._since_range = (math.inf, math.inf)
        self._last_range_s = -math.inf
        self.explained_last = 1.0
        self.expected_last = (math.inf, 0.0)
        self.fit = 1.0
        self._cached: PoseEstimate | None = None

    # -- the belief ------------------------------------------------------------------------------

    def reset(self, row: float, col: float, theta_deg: float, *, sd_cm: float = 3.0, sd_deg: float = 3.0) -> None:
        """Believe the robot stands at (row, col) facing ``theta_deg``, give or take the spreads."""
        self._place(row, col)
        y, x = self._positions()
        cy, cx = (row + 0.5) * self.cell_cm, (col + 0.5) * self.cell_cm
        sd = max(sd_cm, 0.5 * self.step_cm)
        pos = np.exp(-0.5 * ((x - cx) ** 2 + (y - cy) ** 2) / sd**2) * self._free
        prior = np.exp(-0.5 * (self.biases / self.params.compass.bias_sd_deg) ** 2)
        self.p = prior[:, None, None] * pos[None]
        self.p /= self.p.sum()
        self.theta = np.full(self.biases.size, theta_deg % 360.0)
        self.offset[:] = 0.0
        self._cached = None

    def spread(self, radius_cells: float | None = None) -> None:
        """A uniform belief over free floor within ``radius_cells`` of the estimate (relocalisation)."""
        est = self.estimate()
        radius = self.params.filter.recovery_radius_cells if radius_cells is None else radius_cells
        self._place(est.row, est.col)
        y, x = self._positions()
        cy, cx = (est.row + 0.5) * self.cell_cm, (est.col + 0.5) * self.cell_cm
        r = radius * self.cell_cm
        near = (np.abs(x - cx) <= r) & (np.abs(y - cy) <= r) & self._free
        layer = self.p.sum(axis=(1, 2))
        self.p = layer[:, None, None] * near[None] / max(int(near.sum()), 1)
        self.p /= self.p.sum()
        self._cached = None

    def estimate(self) -> PoseEstimate:
        """Mean and spread of the table, in cell units."""
        if self._cached is not None:
            return self._cached
        pos = self.p.sum(axis=0)
        layer = self.p.sum(axis=(1, 2))
        y, x = self._positions()
        mx = float((pos * x).sum()) + float(layer @ self.offset[0]) * self.step_cm
        my = float((pos * y).sum()) + float(layer @ self.offset[1]) * self.step_cm
        dx, dy = x - mx, y - my
        sxx, syy, sxy = float((pos * dx * dx).sum()), float((pos * dy * dy).sum()), float((pos * dx * dy).sum())
        worst = 0.5 * (sxx + syy) + math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
        ref = float(self.theta[int(np.argmax(layer))])
        dth = (self.theta - ref + 180.0) % 360.0 - 180.0
        mth = float(layer @ dth)
        mb = float(layer @ self.biases)
        self._cached = PoseEstimate(
            row=my / self.cell_cm - 0.5,
            col=mx / self.cell_cm - 0.5,
            theta_deg=(ref + mth) % 360.0,
            sd_cm=math.sqrt(max(worst, 0.0)),
            theta_sd_deg=math.sqrt(max(float(layer @ (dth * dth)) - mth * mth, 0.0)),
            bias_deg=mb,
            bias_sd_deg=math.sqrt(max(float(layer @ (self.biases - mb) ** 2), 0.0)),
            scale=self.params.motion.scale_mean,
            fit=self.fit,
        )
        return self._cached

    def explained(self, range_cm: float) -> float:
        """Probability that the static map explains ``range_cm`` read now."""
        e, nearest, jump = self._expected(0.0)
        hit, other, _ = self.beam.terms(e, nearest, jump, range_cm)
        total = float((self.p * (hit + other)).sum())
        return float((self.p * hit).sum()) / total if total > 0 else 0.0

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
        """Fold in one tick's readings (None: unreadable this tick); the PWM and whether the robot drove
        forward are not used (no motor offset, one scale for every drive: the blur covers them)."""
        m, c, f = self.params.motion, self.params.compass, self.params.filter
        dl, dr = self.odometry.step(now_s, ticks)
        ds = 0.5 * (dl + dr)
        dth = math.degrees((dl - dr) / m.track_cm)
        old = self.theta
        if heading_deg is not None and heading_deg != self._last_heading:
            self._last_heading = heading_deg
            _, turned = self.odometry.since(c.lag_s)
            self.theta = (np.asarray(self.bearings.theta(heading_deg - self.biases)) + turned) % 360.0
        elif dth:
            self.theta = (self.theta + dth * m.scale_mean) % 360.0
        if ds:
            self._move(ds, old)
        self._since_range = (self._since_range[0] + abs(ds), self._since_range[1] + abs(dth))
        driven, turned = self._since_range
        if (
            range_cm is not None
            and range_cm < self._far_cm
            and (
                driven >= f.update_min_cm
                or turned >= f.update_min_deg
                or now_s - self._last_range_s >= f.still_update_s
            )
        ):
            self._range(range_cm)
            self._last_range_s = now_s
            self._since_range = (0.0, 0.0)
        total = float(self.p.sum())
        if total > 0 and math.isfinite(total):
            self.p /= total
        else:
            self.spread()
        self._recentre()
        self._cached = None

    def _move(self, ds: float, old: np.ndarray) -> None:
        m, c = self.params.motion, self.params.compass
        half = (self.theta - old + 180.0) % 360.0 - 180.0
        mid = (old + 0.5 * half) * _DEG
        dist = ds * m.scale_mean / self.step_cm
        self.offset += np.stack([dist * np.sin(mid), -dist * np.cos(mid)])
        steps = np.floor(self.offset + 0.5)
        p = self.p
        if steps.any():
            self.offset -= steps
            p = p.copy()
            for k in np.flatnonzero(steps.any(axis=0)):
                p[k] = _shift(_shift(p[k], 1, int(steps[0, k])), 0, int(steps[1, k]))
        # Odometry noise (per tick, plus the unknown slip), and the heading's noise across the track.
        along = (m.along_frac * ds) ** 2 + (m.scale_sd * ds) ** 2
        across = (ds * c.sd_deg * _DEG) ** 2
        var = (along + across) / self.step_cm**2
        p = _blur(_blur(p, 1, var), 2, var)
        walk = c.bias_sd_deg**2 * 2.0 * abs(ds) * 0.01 / c.bias_length_m / self.step_deg**2
        self.p = _blur(p, 0, walk) * self._free

    def _expected(self, lag_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        _, turned = self.odometry.since(lag_s)
        bins = np.rint((self.theta - turned) / self.table.bin_deg).astype(np.intp)
        return self.table.lattice(self.origin[0], self.origin[1], self.window, bins)

    def _range(self, range_cm: float) -> None:
        f = self.params.filter
        e, nearest, jump = self._expected(self.params.range.lag_s)
        hit, other, peak = self.beam.terms(e, nearest, jump, range_cm)
        like = hit + other
        total = float((self.p * like).sum())
        self.explained_last = float((self.p * hit).sum()) / total if total > 0 else 0.0
        quality = float((self.p * (like / (peak + other))).sum())
        self.fit += f.alpha_fast * (quality - self.fit)
        self.p = self.p * like

    # -- the window --------------------------------------------------------------------------------

    def _positions(self) -> tuple[np.ndarray, np.ndarray]:
        """(y, x) cm of every lattice point of the window."""
        idx = np.arange(self.window * self.sub) * self.step_cm
        return (self.origin[0] * self.cell_cm + idx)[:, None], (self.origin[1] * self.cell_cm + idx)[None, :]

    def _place(self, row: float, col: float) -> None:
        """Centre the window on (row, col) and recompute which lattice points are free floor."""
        half = self.window // 2
        self.origin = (int(round(row)) - half, int(round(col)) - half)
        cells_r = np.arange(self.origin[0], self.origin[0] + self.window)
        cells_c = np.arange(self.origin[1], self.origin[1] + self.window)
        on = ((cells_r >= 0) & (cells_r < self.rows))[:, None] & ((cells_c >= 0) & (cells_c < self.cols))[None, :]
        free = on & ~self.blocked[np.clip(cells_r, 0, self.rows - 1)][:, np.clip(cells_c, 0, self.cols - 1)]
        self._free = np.repeat(np.repeat(free, self.sub, axis=0), self.sub, axis=1)

    def _recentre(self) -> None:
        est = self.estimate()
        half = self.window // 2
        dr = int(round(est.row)) - half - self.origin[0]
        dc = int(round(est.col)) - half - self.origin[1]
        if dr == 0 and dc == 0:
            return
        p = _shift(_shift(self.p, 1, -dr * self.sub), 2, -dc * self.sub)
        self._place(est.row, est.col)
        p *= self._free
        total = float(p.sum())
        self.p = p / total if total > 0 else p
        self._cached = None
