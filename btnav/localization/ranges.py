"""What the ultrasonic should read from any pose, from the static map alone: a lazy, bounded table.

For each free cell the table holds, on a lattice of ``(sub + 1) x (sub + 1)`` points spanning the cell and
at ``bins`` headings, the nearest wall (or map edge) over the rays of the sensor's cone that meet their
wall squarely enough to echo (``grazing_deg``), the nearest wall echoing or not, both capped at
``reach_cm``, and how much the first jumps to the neighbouring points and headings (a cone edge grazing a
wall, a corner: places where a small pose error changes the reading a lot, so a reading there says little).
A lookup blends the four lattice points around the pose (bilinear; nearest heading bin), so one update of
hundreds of particles is a few gathers.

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
        side = self.sub + 1
        self._points = side * side
        frac = np.clip(np.arange(side) / self.sub, _INSET, 1.0 - _INSET)
        self._px = np.tile(frac, side)  # point k = j * side + i sits at fraction (i, j) of the cell
        self._py = np.repeat(frac, side)
        # Slot 0: a blocked cell (range 0, always ready); slot 1: a cell not cached (never ready).
        self._slot_of = np.where(self.blocked, _ZERO, _UNCACHED).astype(np.int32)
        total = capacity + 2
        shape = (total, self.bins, self._points)
        self._cone = np.zeros(shape, dtype=np.float16)
        self._cone_all = np.zeros(shape, dtype=np.float16)
        self._jump = np.zeros(shape, dtype=np.float16)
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
        return sum(a.nbytes for a in (self._cone, self._cone_all, self._jump, self._ray, self._slot_of, self._stamp))

    def expected(
        self, x: np.ndarray, y: np.ndarray, theta_deg: np.ndarray, budget_rays: int | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
        """``(range, nearest, jump, valid)`` at each pose: the expected reading (cm, at most ``reach_cm``; 0
        inside a wall), the nearest wall in the cone echoing or not, how far the reading may jump within a
        lattice square and a heading bin, and (only when filling the table would have cast more than
        ``budget_rays`` rays) which values are computed; None: all are.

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
        for t in (self._cone.ravel(), self._cone_all.ravel()):
            t00 = t[base]
            t01 = t[base + 1]
            t10 = t[base + (s + 1)]
            t11 = t[base + (s + 2)]
            top = t00 + (t01 - t00) * fu
            values.append(top + (t10 + (t11 - t10) * fu - top) * fv)
        return values[0], values[1], self._jump.ravel()[base], valid

    def lattice(self, row0: int, col0: int, cells: int, bins: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Expected range, nearest wall and jump (as :meth:`expected`) at the lattice points of a square
        block of ``cells`` x ``cells`` cells from (row0, col0) (points ``i / sub`` of each cell, ``i < sub``:
        ``cells * sub`` per side), at each heading bin of ``bins``: three arrays of shape
        ``(len(bins), cells * sub, cells * sub)``. Cells off the map read 0, like walls."""
        s = self.sub
        rr = np.arange(row0, row0 + cells)
        cc = np.arange(col0, col0 + cells)
        on = ((rr >= 0) & (rr < self.rows))[:, None] & ((cc >= 0) & (cc < self.cols))[None, :]
        r = np.clip(rr, 0, self.rows - 1)[:, None].repeat(cells, 1)
        c = np.clip(cc, 0, self.cols - 1)[None, :].repeat(cells, 0)
        hh = np.asarray(bins, dtype=np.intp) % self.bins
        rk, ck, hk = (np.broadcast_to(a, (hh.size, cells, cells)).ravel() for a in (r, c, hh[:, None, None]))
        slots = np.where(on, self._slot_of[r, c], _ZERO)
        sk = np.broadcast_to(slots, (hh.size, cells, cells)).ravel()
        if not self._cone_ready.ravel()[sk * self.bins + hk].all():
            live = sk != _ZERO
            self._fill(rk[live], ck[live], hk[live], sk[live], None)
            slots = np.where(on, self._slot_of[r, c], _ZERO)
        self._clock += 1
        self._stamp[slots] = self._clock
        local = np.arange(s)[:, None] * (s + 1) + np.arange(s)[None, :]  # (j, i) inside a cell
        idx = (slots[None, :, :, None, None] * self.bins + hh[:, None, None, None, None]) * self._points + local[
            None, None, None, :, :
        ]  # (bins, cell row, cell col, j, i)
        idx = idx.transpose(0, 1, 3, 2, 4).reshape(hh.size, cells * s, cells * s)
        return (
            self._cone.ravel()[idx].astype(np.float64),
            self._cone_all.ravel()[idx].astype(np.float64),
            self._jump.ravel()[idx],
        )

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
                (near + shift) % self.bins for near in (hb - 1, hb, hb + 1) for shift in self._ray_shifts
            }  # the neighbouring headings too: how much the reading jumps
            new = [rb for rb in sorted(needed) if not self._ray_ready[slot, rb]]
            if budget is not None and pending and (len(to_cast) + len(new)) * self._points > budget:
                break
            for rb in new:
                self._ray_ready[slot, rb] = True
                to_cast.append((slot, rr, cc, rb))
            pending.append((slot, hb))
        if to_cast:
            self._cast_bins(to_cast)
        self._cones(np.array(pending, dtype=np.intp))

    def _cones(self, pending: np.ndarray) -> None:
        """The cone's range (the nearest of its rays), the nearest wall echoing or not, and how much either
        jumps, for each (slot, heading bin) of ``pending``."""
        slot, hb = pending[:, 0], pending[:, 1]
        near = (hb[:, None] + np.array([-1, 0, 1]))[:, :, None] + np.array(self._ray_shifts)  # (n, 3, rays)
        rays = self._ray[slot[:, None, None], near % self.bins].astype(np.float32)  # (n, 3, rays, points)
        cones = np.where(rays > 0.0, rays, self.reach_cm).min(axis=2)  # (n, 3, points): the echoing rays
        walls = np.abs(rays).min(axis=2)  # every wall in the cone, echoing or not
        self._cone[slot, hb] = cones[:, 1]
        self._cone_all[slot, hb] = walls[:, 1]
        self._jump[slot, hb] = np.maximum(self._jumps(cones), self._jumps(walls))
        self._cone_ready[slot, hb] = True

    def _jumps(self, ranges: np.ndarray) -> np.ndarray:
        """How far ``ranges`` (n, 3 headings, points) may jump within a lattice square and a heading bin: half
        the change to the neighbouring headings, plus the square's bilinear misfit, per point (n, points)."""
        here = ranges[:, 1]
        side = self.sub + 1
        turned = (0.5 * np.maximum(np.abs(ranges[:, 0] - here), np.abs(ranges[:, 2] - here))).reshape(-1, side, side)
        grid = here.reshape(-1, side, side)
        a, b, c, d = grid[:, :-1, :-1], grid[:, :-1, 1:], grid[:, 1:, :-1], grid[:, 1:, 1:]
        corners = [turned[:, :-1, :-1], turned[:, :-1, 1:], turned[:, 1:, :-1], turned[:, 1:, 1:]]
        jump = np.zeros_like(grid)
        jump[:, :-1, :-1] = np.maximum.reduce(corners) + np.abs(a + d - b - c)  # the square whose first corner it is
        return jump.reshape(len(ranges), -1)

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
        for name in ("_cone", "_cone_all", "_jump", "_ray", "_cone_ready", "_ray_ready", "_stamp"):
            a = getattr(self, name)
            setattr(self, name, np.concatenate([a, np.zeros_like(a)]))
        self._owner.extend([None] * total)
        self._free.extend(range(2 * total - 1, total - 1, -1))
