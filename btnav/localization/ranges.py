"""What the ultrasonic should read from any pose, from the static map alone: a lazy, bounded table.

For each free cell the table holds, on a lattice of ``(sub + 1) x (sub + 1)`` points spanning the cell and
at ``bins`` headings, the interval the reading may fall in: from the nearest wall (or map edge) anywhere in
the sensor's cone, echoing or not, to the nearest wall met squarely enough to echo (``grazing_deg``), both
capped at ``reach_cm``, over the headings ``EDGE_BINS`` either side (a real cone's edges are fuzzy). Where
walls are met squarely the interval is a point; where a cone edge grazes a wall or slips past a corner it
is wide, and a reading there says little. A lookup blends the four lattice points around the pose
(bilinear; nearest heading bin) and widens the interval by how badly the four disagree with a plane (a
corner between them), so one update of hundreds of particles is a few gathers.

Nothing is computed up front: a (cell, heading) pair is filled the first time a lookup needs it, its rays
shared with the neighbouring headings, and only ``capacity`` cells are kept (the least recently used are
dropped), so a 1000 x 1000 floor costs what its visited corner does.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from btnav.localization.rays import cast_faces

#: Lattice points on a cell's edge are cast from this far inside it, so they belong to the cell.
_INSET = 1e-6
#: A real cone's edges are fuzzy: a reading may be what the crisp cone reads this many bins either side.
EDGE_BINS = 1
#: The work of one (cell, heading) cone from cached rays, in rays cast (for the fill budget).
CONE_COST = 0.5
_ZERO, _UNCACHED = 0, 1


class RangeTable:
    """Expected cone ranges over a grid (True = blocked); positions in cm (x along columns, y along rows)."""

    def __init__(
        self,
        blocked: np.ndarray,
        cell_cm: float,
        cone_offsets_deg: Sequence[float],
        *,
        reach_cm: float = 400.0,
        sub: int = 8,
        bins: int = 288,
        capacity: int = 256,
        grazing_deg: float = 0.0,
    ) -> None:
        if sub < 1 or bins < 4 or capacity < 1:
            raise ValueError(f"sub {sub} must be >= 1, bins {bins} >= 4 and capacity {capacity} >= 1")
        self.blocked = np.asarray(blocked, dtype=bool)
        self.rows, self.cols = self.blocked.shape
        self.cell_cm = float(cell_cm)
        self.reach_cm = float(reach_cm)
        self.grazing_deg = float(grazing_deg)
        self.sub, self.bins = int(sub), int(bins)
        self.bin_deg = 360.0 / self.bins
        self._ray_shifts = sorted({int(round(o / self.bin_deg)) for o in cone_offsets_deg})
        self._near = np.arange(-EDGE_BINS, EDGE_BINS + 1)
        side = self.sub + 1
        self._points = side * side
        frac = np.clip(np.arange(side) / self.sub, _INSET, 1.0 - _INSET)
        self._px = np.tile(frac, side)  # point k = j * side + i sits at fraction (i, j) of the cell
        self._py = np.repeat(frac, side)
        # Slot 0: a blocked cell (range 0, always ready); slot 1: a cell not cached (never ready).
        self._slot_of = np.where(self.blocked, _ZERO, _UNCACHED).astype(np.int32)
        total = capacity + 2
        shape = (total, self.bins, self._points)
        self._lo = np.zeros(shape, dtype=np.float16)
        self._hi = np.zeros(shape, dtype=np.float16)
        self._misfit = np.zeros(shape, dtype=np.float16)
        self._ray = np.zeros(shape, dtype=np.float16)
        self._cone_ready = np.zeros((total, self.bins), dtype=bool)
        self._ray_ready = np.zeros((total, self.bins), dtype=bool)
        self._cone_ready[_ZERO] = True
        self._stamp = np.zeros(total, dtype=np.int64)
        self._owner: list[tuple[int, int] | None] = [None] * total
        self._free = list(range(total - 1, 1, -1))
        self._clock = 0

    @property
    def cells_cached(self) -> int:
        """How many cells hold at least one heading."""
        return len(self._owner) - 2 - len(self._free)

    @property
    def nbytes(self) -> int:
        """Memory held by the table's arrays."""
        return sum(a.nbytes for a in (self._lo, self._hi, self._misfit, self._ray, self._slot_of, self._stamp))

    def expected(
        self, x: np.ndarray, y: np.ndarray, theta_deg: np.ndarray, budget_rays: int | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """``(lo, hi, valid)`` at each pose: the interval the reading may fall in (cm, at most ``reach_cm``;
        0 inside a wall), and (only when filling the table would have cast more than ``budget_rays`` rays)
        which values are computed; None: all are.

        Positions must lie on the map (``0 <= x < cols * cell_cm``, same for y) and headings in [0, 360).
        """
        inv = 1.0 / self.cell_cm
        fx = x * inv
        fy = y * inv
        c = fx.astype(np.intp)
        r = fy.astype(np.intp)
        s = self.sub
        u = (fx - c) * s
        v = (fy - r) * s
        i0 = u.astype(np.intp)
        j0 = v.astype(np.intp)
        fu = u - i0
        fv = v - j0
        h = (theta_deg * (1.0 / self.bin_deg) + 0.5).astype(np.intp)
        h %= self.bins
        slots = self._slot_of[r, c]
        key = slots * self.bins + h
        valid = None
        if not self._cone_ready.ravel()[key].all():
            self._fill(r, c, h, slots, budget_rays)
            slots = self._slot_of[r, c]
            key = slots * self.bins + h
            if budget_rays is not None:
                valid = self._cone_ready.ravel()[key]
        self._clock += 1
        self._stamp[slots] = self._clock
        base = key * self._points + j0 * (s + 1) + i0
        values = []
        for t in (self._lo.ravel(), self._hi.ravel()):
            t00 = t[base]
            t01 = t[base + 1]
            t10 = t[base + (s + 1)]
            t11 = t[base + (s + 2)]
            top = t00 + (t01 - t00) * fu
            values.append(top + (t10 + (t11 - t10) * fu - top) * fv)
        misfit = self._misfit.ravel()[base]
        return values[0] - misfit, values[1] + misfit, valid

    def _fill(self, r: np.ndarray, c: np.ndarray, h: np.ndarray, slots: np.ndarray, budget: int | None) -> None:
        """Compute the (cell, heading) pairs the lookup needs that are not ready yet, the most needed first,
        casting at most ``budget`` rays (None: all of them)."""
        missing = ~self._cone_ready.ravel()[slots * self.bins + h]
        wanted = np.sort((r[missing] * self.cols + c[missing]) * self.bins + h[missing])
        starts = np.flatnonzero(np.concatenate(([True], wanted[1:] != wanted[:-1])))
        keys = wanted[starts]
        counts = np.diff(np.append(starts, wanted.size))
        self._clock += 1
        self._stamp[slots] = self._clock  # in use by this lookup: never evicted by this fill
        pending: list[tuple[int, int]] = []
        to_cast: list[tuple[int, int, int, int]] = []
        for key in keys[np.argsort(-counts, kind="stable")].tolist():
            cell, hb = divmod(key, self.bins)
            rr, cc = divmod(cell, self.cols)
            slot = int(self._slot_of[rr, cc])
            if slot == _UNCACHED:
                slot = self._take_slot((rr, cc))
                self._slot_of[rr, cc] = slot
            needed = {
                (hb + near + shift) % self.bins for near in self._near for shift in self._ray_shifts
            }  # the neighbouring headings too: how much the reading jumps
            new = [rb for rb in sorted(needed) if not self._ray_ready[slot, rb]]
            cost = (len(to_cast) + len(new) + CONE_COST * (len(pending) + 1)) * self._points
            if budget is not None and pending and cost > budget:
                break
            for rb in new:
                self._ray_ready[slot, rb] = True
                to_cast.append((slot, rr, cc, rb))
            pending.append((slot, hb))
        if to_cast:
            self._cast_bins(to_cast)
        self._cones(np.array(pending, dtype=np.intp))

    def _cones(self, pending: np.ndarray) -> None:
        """The reading's interval at each lattice point, and each lattice square's misfit to a plane, for each
        (slot, heading bin) of ``pending``."""
        slot, hb = pending[:, 0], pending[:, 1]
        near = (hb[:, None] + self._near)[:, :, None] + np.array(self._ray_shifts)  # (n, headings, rays)
        rays = self._ray[slot[:, None, None], near % self.bins].astype(np.float32)  # (n, headings, rays, points)
        echo = np.where(rays > 0.0, rays, self.reach_cm).min(axis=2)  # (n, headings, points): echoing rays
        walls = np.abs(rays).min(axis=2)  # every wall in the cone, echoing or not
        lo, hi = walls.min(axis=1), echo.max(axis=1)  # (n, points)
        side = self.sub + 1
        misfit = np.zeros((len(slot), side, side), dtype=np.float32)
        for grid in (lo.reshape(-1, side, side), hi.reshape(-1, side, side)):
            a, b, c, d = grid[:, :-1, :-1], grid[:, :-1, 1:], grid[:, 1:, :-1], grid[:, 1:, 1:]
            misfit[:, :-1, :-1] = np.maximum(misfit[:, :-1, :-1], np.abs(a + d - b - c))  # by its first corner
        self._lo[slot, hb] = lo
        self._hi[slot, hb] = hi
        self._misfit[slot, hb] = misfit.reshape(len(slot), -1)
        self._cone_ready[slot, hb] = True

    def _cast_bins(self, to_cast: list[tuple[int, int, int, int]]) -> None:
        """Cast the lattice's rays of each (slot, row, col, ray bin) and store them, capped at reach."""
        cs = self.cell_cm
        spec = np.array(to_cast, dtype=float)
        xs = (spec[:, 2:3] + self._px) * cs
        ys = (spec[:, 1:2] + self._py) * cs
        phis = np.repeat(spec[:, 3] * self.bin_deg, self._points)
        d, square = cast_faces(self.blocked, cs, xs, ys, phis, self.reach_cm)
        d = np.minimum(d, self.reach_cm)
        glances = (square < math.sin(math.radians(self.grazing_deg))) & (d < self.reach_cm)
        d = np.where(glances, -d, d)  # stored negative: a wall this ray meets too flat to echo, maybe
        idx = spec[:, :1].astype(np.intp), spec[:, 3:4].astype(np.intp)
        self._ray[idx[0][:, 0], idx[1][:, 0]] = d.reshape(len(to_cast), self._points)

    def _take_slot(self, cell: tuple[int, int]) -> int:
        """A slot for ``cell``: a free one, else the least recently used (its cell forgets its table)."""
        if not self._free:
            slot = int(np.argmin(self._stamp[2:])) + 2
            if self._stamp[slot] == self._clock:  # every cached cell is in use by this very lookup
                self._grow()
                return self._take_slot(cell)
            old = self._owner[slot]
            assert old is not None
            self._slot_of[old] = _UNCACHED
            self._free.append(slot)
        slot = self._free.pop()
        self._owner[slot] = cell
        self._cone_ready[slot] = False
        self._ray_ready[slot] = False
        self._stamp[slot] = self._clock
        return slot

    def _grow(self) -> None:
        """Double the pools: only when one lookup spans more cells than they hold."""
        total = len(self._owner)
        for name in ("_lo", "_hi", "_misfit", "_ray", "_cone_ready", "_ray_ready", "_stamp"):
            a = getattr(self, name)
            setattr(self, name, np.concatenate([a, np.zeros_like(a)]))
        self._owner.extend([None] * total)
        self._free.extend(range(2 * total - 1, total - 1, -1))
