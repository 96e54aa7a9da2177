"""A mission's route: the key points in tour order and the cell path of every leg between them."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from btnav.errors import PlanningError
from btnav.planning.astar import astar
from btnav.planning.distances import UNREACHABLE, distance_matrix
from btnav.planning.grid import Cell, Grid
from btnav.planning.tsp import Tour, solve_tour

if TYPE_CHECKING:  # planning stays pure: a Mission is only read, never imported at run time
    from btnav.formats.mission import Mission

#: The name of the robot's own cell as the first leg's origin in a replan.
HERE = "here"
#: The longest route planned, in cells: its legs' paths are held in memory (about 250 bytes a cell with
#: ``btnav plan --json``), and at a cell a second it is over four days of driving.
MAX_ROUTE_CELLS = 400_000


@dataclass(frozen=True)
class Leg:
    """One leg of a route: the cells from one key point to the next, both ends included."""

    origin: str
    to: str
    path: tuple[Cell, ...]
    length: int  # steps, len(path) - 1


@dataclass(frozen=True)
class Route:
    """Key points in visiting order with the legs between them, and how the order was found."""

    order: tuple[str, ...]
    legs: tuple[Leg, ...]
    length: int  # the steps of all legs
    method: str  # the tour solver used: exact, anneal or nearest
    optimal: bool  # True only when the solver proved the order shortest
    baseline_length: int  # the nearest-neighbour order's length over the same distances (the paper's "without SA")
    unreachable: tuple[str, ...] = ()  # key points left out because no way leads there, in input order


def plan_route(
    mission: Mission, method: str | None = None, seed: int | None = None, time_limit_s: float | None = None
) -> Route:
    """The closed tour of a mission from its start key point back to it, with every leg's path.

    ``method``, ``seed`` and ``time_limit_s`` default to the mission's planner settings. Raises
    PlanningError naming every key point that cannot be reached from the start.
    """
    names = list(mission.keypoints)
    cells = list(mission.keypoints.values())
    dist = distance_matrix(mission.grid, cells)
    home = names.index(mission.start)
    lost = [f"{name!r} {cells[i]}" for i, name in enumerate(names) if dist[home, i] == UNREACHABLE]
    if lost:
        raise PlanningError(f"no way from the start {mission.start!r} {cells[home]} to key points {', '.join(lost)}")
    tour = solve_tour(
        dist,
        start=home,
        method=mission.planner.tsp if method is None else method,
        seed=mission.planner.seed if seed is None else seed,
        time_limit_s=mission.planner.time_limit_s if time_limit_s is None else time_limit_s,
    )
    _check_length(tour)
    baseline = solve_tour(dist, start=home, method="nearest")
    order = [*tour.order, home]
    legs = _legs(mission.grid, names, cells, dist, order)
    return _route([names[i] for i in order], legs, tour, baseline.length, ())


def replan(
    grid: Grid,
    blocked: Iterable[Cell],
    here: Cell,
    remaining: Mapping[str, Cell] | Iterable[tuple[str, Cell]],
    home: str,
    method: str = "auto",
    seed: int = 0,
    time_limit_s: float | None = None,
) -> Route:
    """A new route from the robot's cell ``here`` through the ``remaining`` key points, ending at ``home``.

    ``remaining`` maps the names of the key points still to visit to their cells (a dict, or pairs), and
    must include ``home``, where the route ends; visited points are simply left out of it. ``blocked``
    cells (an iterable of cells, or a dict cell -> until when) are avoided. Key points that can no longer
    be reached go into ``unreachable`` and out of the order; when ``home`` is one of them, the route ends
    at the last point it can reach. The first leg starts at ``HERE``.
    """
    points = dict(remaining)
    if home not in points:
        raise PlanningError(f"home {home!r} is not among the remaining key points {', '.join(map(repr, points))}")
    grid = grid.with_obstacles(blocked)
    names = list(points)
    cells = [here, *points.values()]
    dist = distance_matrix(grid, cells)
    if dist[0, 0] == UNREACHABLE:
        raise PlanningError(f"the robot's cell {here} is blocked or off the map; no route can start there")
    kept = [0, *(i + 1 for i in range(len(names)) if dist[0, i + 1] != UNREACHABLE)]
    lost = tuple(name for i, name in enumerate(names) if dist[0, i + 1] == UNREACHABLE)
    sub = dist[np.ix_(kept, kept)]
    if home in lost:
        # A free end: a zero-cost extra point to finish at, so the path may stop wherever is best.
        sub = np.pad(sub, ((0, 1), (0, 1)))
        end = len(kept)
    else:
        end = kept.index(names.index(home) + 1)
    tour = solve_tour(sub, start=0, method=method, seed=seed, time_limit_s=time_limit_s, end=end)
    _check_length(tour)
    baseline = solve_tour(sub, start=0, method="nearest", end=end)
    order = [kept[i] for i in tour.order if i < len(kept)]
    labels = [HERE, *names]
    legs = _legs(grid, labels, cells, dist, order)
    return _route([labels[i] for i in order[1:]], legs, tour, baseline.length, lost)


def _check_length(tour: Tour) -> None:
    """Refuse a tour longer than MAX_ROUTE_CELLS before its paths are built."""
    if tour.length > MAX_ROUTE_CELLS:
        raise PlanningError(
            f"the shortest tour found is {tour.length} cells long, over the limit of {MAX_ROUTE_CELLS}; "
            "split the mission into smaller ones"
        )


def _legs(grid: Grid, names: list[str], cells: list[Cell], dist: np.ndarray, order: list[int]) -> tuple[Leg, ...]:
    """The A* path of each consecutive pair of ``order`` (indices of names, cells and dist), checked against dist."""
    legs = []
    for a, b in zip(order, order[1:]):
        path = astar(grid, cells[a], cells[b])
        if path is None or len(path) - 1 != dist[a, b]:
            raise PlanningError(f"A* and the distance matrix disagree from {names[a]!r} to {names[b]!r}")
        legs.append(Leg(names[a], names[b], tuple(path), int(dist[a, b])))
    return tuple(legs)


def _route(order: list[str], legs: tuple[Leg, ...], tour: Tour, baseline: int | float, lost: tuple[str, ...]) -> Route:
    """A Route from its parts, its length the sum of its legs."""
    return Route(
        order=tuple(order),
        legs=legs,
        length=sum(leg.length for leg in legs),
        method=tour.method,
        optimal=tour.optimal,
        baseline_length=int(baseline),
        unreachable=lost,
    )
