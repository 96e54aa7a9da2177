"""The order of the key points: a shortest tour over a symmetric distance matrix (the paper's TSP step).

Three solvers: ``exact`` (Held-Karp dynamic programming, proves the optimum, up to 16 points),
``anneal`` (the paper's simulated annealing, run as annealing over 2-opt/Or-opt local optima) and
``nearest`` (nearest neighbour, the paper's "without SA" baseline). ``auto`` picks exact up to 12 points
(13 for an open path, whose table is as small) and anneal beyond.
"""

from __future__ import annotations

import math
import random
import time
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from btnav.errors import PlanningError

METHODS = ("auto", "exact", "anneal", "nearest")
#: The most points the exact solver takes (its table has 2^(n-1) x (n-1) entries).
EXACT_MAX_POINTS = 16
#: Up to this many points ``auto`` uses the exact solver (one more for an open path), beyond it the annealer.
AUTO_EXACT_MAX_POINTS = 12


@dataclass(frozen=True)
class Tour:
    """A visiting order over the matrix indices, its length and how it was found."""

    order: tuple[int, ...]  # starts at the start; ends at the end of an open path
    length: int | float  # includes the edge back to the start of a closed tour
    optimal: bool  # True only when the solver proved it
    method: str  # the solver actually used: exact, anneal or nearest


def solve_tour(
    dist: np.ndarray,
    start: int = 0,
    method: str = "auto",
    seed: int | None = None,
    time_limit_s: float | None = None,
    end: int | None = None,
) -> Tour:
    """The shortest tour found over ``dist``: closed back to ``start``, or an open path to ``end``.

    ``dist`` is a square symmetric matrix of integers or floats; a negative (or non-finite) entry off the
    diagonal marks a pair with no way between them and is refused, never used. ``end=None`` asks for a
    closed tour from and back to ``start``; ``end=k`` for a path from ``start`` through every other index
    ending at ``k`` (``k == start`` only when there is a single point). ``seed`` (None means 0) and
    ``time_limit_s`` steer the annealer only: it runs a fixed number of kicks that grows with n, so the
    same seed always gives the same tour, and stops early when ``time_limit_s`` runs out first.
    """
    d = _checked(dist, start, end)
    n = len(d)
    if method not in METHODS:
        raise PlanningError(f"unknown tour method {method!r}; use one of {', '.join(METHODS)}")
    if method == "auto":
        # The exact table grows with the points between the two ends: a path has one fewer than a tour.
        method = "exact" if n - (end is not None) <= AUTO_EXACT_MAX_POINTS else "anneal"
    if method == "exact":
        order = _held_karp(d, start, end)
    elif method == "anneal":
        order = _anneal(d, start, end, random.Random(0 if seed is None else seed), time_limit_s)
    else:
        order = _nearest(d, start, end)
    # With at most three points (two for a path's middle) every order is as long as any other.
    return Tour(tuple(order), tour_length(d, order, closed=end is None), method == "exact" or n <= 3, method)


def tour_length(dist: np.ndarray, order: tuple[int, ...] | list[int], closed: bool) -> int | float:
    """The length of ``order`` over ``dist``, with the edge back to the first index when ``closed``."""
    legs = list(zip(order, order[1:]))
    if closed and len(order) > 1:
        legs.append((order[-1], order[0]))
    total = sum(dist[a, b] for a, b in legs) if legs else dist.dtype.type(0)
    return int(total) if np.issubdtype(dist.dtype, np.integer) else float(total)


def _checked(dist: np.ndarray, start: int, end: int | None) -> np.ndarray:
    """``dist`` as a validated square array, or a PlanningError that says what is wrong with it."""
    d = np.asarray(dist)
    if d.ndim != 2 or d.shape[0] != d.shape[1] or d.shape[0] == 0:
        raise PlanningError(f"a tour needs a non-empty square distance matrix, not shape {d.shape}")
    if not (np.issubdtype(d.dtype, np.integer) or np.issubdtype(d.dtype, np.floating)):
        raise PlanningError(f"distances must be integers or floats, not {d.dtype}")
    n = len(d)
    if not 0 <= start < n:
        raise PlanningError(f"start {start} is not an index of the {n} points")
    if end is not None and not 0 <= end < n:
        raise PlanningError(f"end {end} is not an index of the {n} points")
    if end == start and n > 1:
        raise PlanningError(f"end {end} equals start; for a tour back to the start pass end=None")
    if not np.array_equal(d, d.T):
        raise PlanningError("the distance matrix is not symmetric")
    bad = ~np.isfinite(d) | (d < 0)
    np.fill_diagonal(bad, False)
    if bad.any():
        pairs = ", ".join(f"{i}-{j}" for i, j in np.argwhere(np.triu(bad))[:10])
        raise PlanningError(f"no way between points {pairs}; leave unreachable points out of the tour")
    return d


def _nearest(d: np.ndarray, start: int, end: int | None) -> list[int]:
    """Nearest-neighbour order from ``start`` (ties to the lower index), ``end`` kept for last."""
    left = np.ones(len(d), dtype=bool)
    left[start] = False
    if end is not None:
        left[end] = False
    order = [start]
    for _ in range(int(left.sum())):
        row = np.where(left, d[order[-1]], np.inf)
        nxt = int(np.argmin(row))
        left[nxt] = False
        order.append(nxt)
    if end is not None and end != start:
        order.append(end)
    return order


def _held_karp(d: np.ndarray, start: int, end: int | None) -> list[int]:
    """The optimal order by Held-Karp dynamic programming, one numpy step per subset size.

    ``best[S, j]`` is the shortest path from ``start`` through the subset ``S`` of the inner points that
    ends at inner point ``j``; the inner points are all but ``start`` (and ``end`` for an open path).
    """
    n = len(d)
    if n > EXACT_MAX_POINTS:
        raise PlanningError(f"the exact solver takes at most {EXACT_MAX_POINTS} points, not {n}; use anneal (or auto)")
    last = start if end is None else end
    inner = [i for i in range(n) if i != start and i != last]
    m = len(inner)
    if m == 0:
        return [start] if last == start else [start, last]
    w = d.astype(np.float64)
    step = w[np.ix_(inner, inner)]  # step[k, j]: from inner point k to inner point j
    bits = 1 << np.arange(m)
    best = np.full((1 << m, m), np.inf)
    best[bits, np.arange(m)] = w[start, inner]
    sizes = ((np.arange(1 << m)[:, None] >> np.arange(m)) & 1).sum(axis=1)
    for size in range(2, m + 1):
        subsets = np.flatnonzero(sizes == size)
        without = subsets[:, None] ^ bits  # the subset without j, for every j
        # came[s, j, k]: through subset[s] without j, ending at k, then on to j.
        came = best[without] + step.T[None, :, :]
        ends = came.min(axis=2)
        ends[(subsets[:, None] & bits) == 0] = np.inf  # j must be in the subset
        best[subsets] = ends
    full = (1 << m) - 1
    j = int(np.argmin(best[full] + w[inner, last]))
    backwards = []
    subset = full
    while True:
        backwards.append(inner[j])
        before = subset ^ (1 << j)
        if not before:
            break
        j = int(np.argmin(best[before] + step[:, j]))
        subset = before
    order = [start, *reversed(backwards)]
    return order if last == start else [*order, last]


def _anneal(d: np.ndarray, start: int, end: int | None, rng: random.Random, time_limit_s: float | None) -> list[int]:
    """Simulated annealing over local optima (iterated local search), from the nearest-neighbour tour.

    Each step kicks the current tour with a random double bridge (two short segments swapped), descends
    to a 2-opt and Or-opt local optimum with neighbour lists, and keeps the result by the Metropolis rule
    at a temperature falling to zero; the best tour seen is returned, so never a worse one than the
    start. An open path is solved as a closed tour whose edge end-start is made so cheap that every
    tour worth keeping uses it. The number of kicks is fixed by n, so a seed always gives the same tour;
    ``time_limit_s`` stops the run earlier when it is reached first (and cools faster to match).
    """
    n = len(d)
    order = _nearest(d, start, end)
    if n <= 3:
        return order
    weights = d.tolist()
    anchor = 0
    if end is not None:
        anchor = -(n * int(math.ceil(float(d.max()))) + 1)  # every tour without the edge is longer
        weights[start][end] = weights[end][start] = anchor
    floats = np.issubdtype(d.dtype, np.floating)
    eps = 1e-9 * float(np.abs(d).max()) if floats else 0
    nearest_first = np.argsort(np.array(weights, dtype=np.float64) + np.diag(np.full(n, np.inf)), axis=1)
    neighbours = nearest_first[:, : min(n - 1, _NEIGHBOURS)].tolist()

    search = _LocalSearch(weights, neighbours, order, eps)
    search.descend(range(n))
    best, best_cost = search.tour[:], search.cost
    kicks = _kick_budget(n)
    deadline = None if time_limit_s is None else time.perf_counter() + time_limit_s
    temperature0 = _TEMPERATURE * (search.cost - anchor) / n
    for done in range(kicks):
        progress = done / kicks
        if deadline is not None:
            left = deadline - time.perf_counter()
            if left <= 0:
                break
            progress = max(progress, 1 - left / (time_limit_s or left))
        saved, saved_cost = search.tour[:], search.cost
        if n <= _RESTART_BELOW:  # too few points for a double bridge to leave the basin: start afresh
            search.descend(search.restart(rng))
        else:
            search.descend(search.double_bridge(rng))
        if search.cost < best_cost - eps:
            best, best_cost = search.tour[:], search.cost
        worse = search.cost - saved_cost
        if worse > eps:
            temperature = temperature0 * (1 - progress)
            if temperature <= 0 or rng.random() >= math.exp(-worse / temperature):
                search.reset(saved, saved_cost)
    i = best.index(start)
    order = best[i:] + best[:i]
    if end is not None and order[-1] != end:
        order = [start, *reversed(order[1:])]
    return order


_NEIGHBOURS = 10  # candidate neighbours per point in the local search
_TEMPERATURE = 0.03  # starting temperature, as a share of the mean edge of the first local optimum
_SEGMENT = 30  # longest segment a double bridge moves
_RESTART_BELOW = 10  # below this many points a kick is a random restart (a double bridge moves single points)


def _kick_budget(n: int) -> int:
    """The annealer's kicks: a few milliseconds for n <= 12, about half a second for n = 100 (CPython), capped."""
    return min(8 * n + n * n // 4, 20_000)


class _LocalSearch:
    """A tour as an array with positions, improved by 2-opt and Or-opt moves from neighbour lists."""

    def __init__(self, weights: list[list], neighbours: list[list[int]], order: list[int], eps: float) -> None:
        self.w = weights
        self.neighbours = neighbours
        self.eps = eps
        self.n = len(order)
        self.tour = list(order)
        self.pos = [0] * self.n
        for i, c in enumerate(self.tour):
            self.pos[c] = i
        self.cost = sum(weights[a][b] for a, b in zip(order, order[1:] + order[:1]))

    def reset(self, tour: list[int], cost: int | float) -> None:
        """Go back to a saved tour."""
        self.tour = tour
        for i, c in enumerate(tour):
            self.pos[c] = i
        self.cost = cost

    def restart(self, rng: random.Random) -> list[int]:
        """A random tour (the local search then descends from it); returns every point, all to revisit."""
        tour = self.tour[:]
        rng.shuffle(tour)
        w = self.w
        self.reset(tour, sum(w[tour[i - 1]][tour[i]] for i in range(len(tour))))
        return tour

    def double_bridge(self, rng: random.Random) -> list[int]:
        """Swap two short adjacent segments at a random place; return the points at the cut edges."""
        n, t = self.n, self.tour
        cut = rng.randrange(n)
        t = t[cut:] + t[:cut]
        longest = max(1, min(_SEGMENT, (n - 1) // 3))
        b = rng.randint(1, longest)
        c = rng.randint(1, longest)
        # t[0] | t[1 .. b] | t[b+1 .. b+c] | rest  ->  t[0] | second | first | rest
        first, second, rest = t[1 : b + 1], t[b + 1 : b + c + 1], t[b + c + 1 :]
        after = rest[0] if rest else t[0]
        w = self.w
        self.cost += (
            w[t[0]][second[0]]
            + w[second[-1]][first[0]]
            + w[first[-1]][after]
            - w[t[0]][first[0]]
            - w[first[-1]][second[0]]
            - w[second[-1]][after]
        )
        self.reset([t[0], *second, *first, *rest], self.cost)
        return [t[0], first[0], first[-1], second[0], second[-1], after]

    def descend(self, points: Iterable[int]) -> None:
        """Apply improving moves around ``points`` (and wherever moves touch) until none is left."""
        queue = deque(points)
        queued = bytearray(self.n)
        for p in queue:
            queued[p] = 1
        while queue:
            a = queue.popleft()
            queued[a] = 0
            touched = self._two_opt(a) or self._or_opt(a)
            if touched:
                for p in touched:
                    if not queued[p]:
                        queued[p] = 1
                        queue.append(p)

    def _two_opt(self, a: int) -> tuple[int, ...] | None:
        """The first improving 2-opt move that adds an edge from ``a`` to a near neighbour, applied."""
        w, wa, eps, n, t, pos = self.w, self.w[a], self.eps, self.n, self.tour, self.pos
        for direction in (1, -1):
            b = t[(pos[a] + direction) % n]
            ab = wa[b]
            for c in self.neighbours[a]:
                ac = wa[c]
                if ac >= ab:
                    break
                e = t[(pos[c] + direction) % n]
                gain = ab + w[c][e] - ac - w[b][e]
                if gain > eps:
                    self._exchange(a, b, c, e)
                    self.cost -= gain
                    return (a, b, c, e)
        return None

    def _or_opt(self, a: int) -> tuple[int, ...] | None:
        """The first improving move of a segment of 1-3 points that starts at ``a`` elsewhere, applied.

        The segment runs from ``a`` either way along the tour; it goes next to a near neighbour of one of
        its ends, on either side of that neighbour and in whichever orientation that needs.
        """
        w, eps, n, t, pos = self.w, self.eps, self.n, self.tour, self.pos
        for direction in (1, -1):
            p = t[(pos[a] - direction) % n]
            segment = [a]
            sk = a
            for k in range(1, min(3, n - 4) + 1):
                if k > 1:
                    sk = t[(pos[sk] + direction) % n]
                    segment.append(sk)
                nx = t[(pos[sk] + direction) % n]
                removed = w[p][a] + w[sk][nx] - w[p][nx]
                if removed <= eps:
                    continue
                for end_point, other in ((a, sk), (sk, a))[: 1 if k == 1 else 2]:
                    we = w[end_point]
                    for c in self.neighbours[end_point]:
                        ec = we[c]
                        if ec >= removed:
                            break
                        if c in segment:
                            continue
                        # Between c and the point after it (end_point beside c), or the point before it.
                        y = t[(pos[c] + direction) % n]
                        if y not in segment:
                            gain = removed - ec - w[other][y] + w[c][y]
                            if gain > eps:
                                return self._move_segment(p, a, sk, nx, c, y, end_point, gain)
                        x = t[(pos[c] - direction) % n]
                        if x not in segment:
                            gain = removed - ec - w[other][x] + w[x][c]
                            if gain > eps:
                                return self._move_segment(p, a, sk, nx, x, c, other, gain)
        return None

    def _move_segment(
        self, p: int, s1: int, sk: int, nx: int, x: int, y: int, next_to_x: int, gain: int | float
    ) -> tuple[int, ...]:
        """Move the segment s1..sk (between p and nx) between x and y, ``next_to_x`` beside x; the points touched."""
        self._exchange(p, s1, x, y)  # p x .. nx sk .. s1 y
        self._exchange(p, x, nx, sk)  # p nx .. x sk .. s1 y
        if next_to_x == s1:
            self._exchange(x, sk, s1, y)  # p nx .. x s1 .. sk y
        self.cost -= gain
        return (p, nx, s1, sk, x, y)

    def _exchange(self, a: int, b: int, c: int, e: int) -> None:
        """Replace the tour edges a-b and c-e (same direction) by a-c and b-e, reversing a stretch."""
        i = self.pos[a] + 1
        if self.tour[i if i < self.n else 0] == b:
            self._reverse(self.pos[b], self.pos[c])
        else:
            self._reverse(self.pos[a], self.pos[e])

    def _reverse(self, i: int, j: int) -> None:
        """Reverse the tour from position i forwards to position j, or the rest when that is shorter."""
        n, t, pos = self.n, self.tour, self.pos
        size = (j - i) % n + 1
        if 2 * size > n:
            i, j, size = (j + 1) % n, (i - 1) % n, n - size
        for _ in range(size // 2):
            a, b = t[i], t[j]
            t[i], t[j] = b, a
            pos[b], pos[a] = i, j
            i += 1
            if i == n:
                i = 0
            j -= 1
            if j < 0:
                j = n - 1
