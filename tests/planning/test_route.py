"""Routes: a mission's closed tour with A* legs, and replans from wherever the robot is."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from btnav.errors import PlanningError
from btnav.formats.mission import Bearings, Mission, PlannerConfig
from btnav.planning import Grid, Route, plan_route, replan
from tests.planning.reference import assert_valid_path, bfs, grids

ROWS = [
    "..........",
    ".####.....",
    ".#........",
    ".#..###...",
    "......#...",
    "..........",
]
POINTS = {"A": (0, 0), "B": (2, 3), "C": (5, 9), "D": (0, 9), "E": (4, 7)}


def mission(rows=ROWS, keypoints=POINTS, start="A", planner: PlannerConfig | None = None) -> Mission:
    """A small mission built straight from the dataclasses."""
    return Mission(
        name="test",
        grid=Grid.from_rows(rows),
        cell_size_cm=60.96,
        keypoints=dict(keypoints),
        start=start,
        start_facing="forward",
        bearings=Bearings(0, 90, 180, 270),
        planner=planner or PlannerConfig(),
    )


def assert_legs_are_shortest(route: Route, grid: Grid, cells: dict[str, tuple[int, int]], blocked=frozenset()):
    """Legs chain from one to the next, each a valid path as long as BFS says, adding up to the length."""
    for leg, nxt in zip(route.legs, route.legs[1:]):
        assert leg.to == nxt.origin and leg.path[-1] == nxt.path[0]
    for leg in route.legs:
        assert_valid_path(grid, list(leg.path), cells[leg.origin], cells[leg.to], blocked)
        assert leg.length == len(leg.path) - 1 == bfs(grid, cells[leg.origin], blocked)[cells[leg.to]]
    assert route.length == sum(leg.length for leg in route.legs)


def test_plan_route_is_a_closed_tour_from_the_start():
    """The order starts and ends at the start key point and visits every other key point once."""
    route = plan_route(mission())
    assert route.order[0] == route.order[-1] == "A"
    assert sorted(route.order[1:]) == sorted(POINTS)
    assert [leg.origin for leg in route.legs] == list(route.order[:-1])
    assert [leg.to for leg in route.legs] == list(route.order[1:])
    assert route.unreachable == ()


def test_plan_route_legs_equal_bfs():
    """Every leg is a valid shortest path between its key points."""
    m = mission()
    assert_legs_are_shortest(plan_route(m), m.grid, POINTS)


def test_plan_route_exact_is_optimal_and_beats_the_baseline():
    """The default (auto, exact here) order is proven shortest, so never longer than nearest neighbour."""
    route = plan_route(mission())
    assert route.method == "exact" and route.optimal
    assert route.length <= route.baseline_length
    assert plan_route(mission(), method="nearest").length == route.baseline_length


def test_plan_route_takes_the_planner_settings_unless_overridden():
    """method comes from mission.planner.tsp unless given as an argument."""
    m = mission(planner=PlannerConfig(tsp="anneal", seed=4))
    assert plan_route(m).method == "anneal"
    assert plan_route(m, method="nearest").method == "nearest"
    assert plan_route(m) == plan_route(m, seed=4)


def test_plan_route_names_every_unreachable_key_point():
    """Key points walled off from the start make plan_route raise, naming each of them."""
    rows = ["...#...", "...#...", "...#..."]
    keypoints = {"A": (0, 0), "B": (2, 6), "C": (1, 1), "D": (0, 5)}
    with pytest.raises(PlanningError, match="'B'.*'D'"):
        plan_route(mission(rows, keypoints))


def test_plan_route_with_a_single_key_point():
    """A mission of one key point is a route of one empty leg."""
    route = plan_route(mission(keypoints={"A": (3, 3)}))
    assert route.order == ("A", "A") and route.length == 0 and len(route.legs) == 1


def test_replan_leaves_out_visited_and_ends_at_home():
    """A replan orders only the remaining points, starts its first leg at 'here' and ends at home."""
    m = mission()
    remaining = {"A": POINTS["A"], "C": POINTS["C"], "E": POINTS["E"]}
    route = replan(m.grid, {}, (2, 5), remaining, home="A")
    assert route.order[-1] == "A" and sorted(route.order) == ["A", "C", "E"]
    assert route.legs[0].origin == "here" and route.legs[0].path[0] == (2, 5)
    assert_legs_are_shortest(route, m.grid, {**remaining, "here": (2, 5)})


def test_replan_reorders_around_blocked_cells():
    """A blocked corridor changes the best order, and the legs go round the blocked cells."""
    rows = ["...........", ".#########.", "..........."]
    grid = Grid.from_rows(rows)
    remaining = {"home": (0, 0), "far": (2, 10), "near": (2, 1)}
    free = replan(grid, [], (0, 5), remaining, home="home")
    assert free.order == ("far", "near", "home")
    blocked = {(0, 6): 30.0}
    around = replan(grid, blocked, (0, 5), remaining, home="home")
    assert around.order == ("near", "far", "home")
    assert_legs_are_shortest(around, grid, {**remaining, "here": (0, 5)}, frozenset(blocked))


def test_replan_reports_unreachable_points_and_drops_them():
    """Points walled off by blocked cells are named in unreachable, in input order, and left out of the order."""
    rows = ["....#...", "....#...", "........"]
    grid = Grid.from_rows(rows)
    remaining = {"x": (0, 7), "home": (0, 0), "y": (1, 6), "z": (2, 1)}
    route = replan(grid, [(2, 4)], (1, 1), remaining, home="home")
    assert route.unreachable == ("x", "y")
    assert sorted(route.order) == ["home", "z"] and route.order[-1] == "home"


def test_replan_when_home_is_unreachable_ends_at_the_last_reachable_point():
    """An unreachable home is reported and the route ends wherever the reachable points are best finished."""
    rows = ["....#...", "....#...", "........"]
    grid = Grid.from_rows(rows)
    remaining = {"home": (0, 7), "p": (2, 0), "q": (0, 3)}
    route = replan(grid, [(2, 4)], (2, 2), remaining, home="home")
    assert route.unreachable == ("home",)
    assert route.order == ("p", "q") and route.length == 2 + 5


def test_replan_accepts_pairs():
    """remaining may be a sequence of (name, cell) pairs as well as a dict."""
    grid = Grid.from_rows(["....", "...."])
    pairs = [("home", (0, 0)), ("b", (1, 3))]
    assert replan(grid, (), (0, 1), pairs, "home") == replan(grid, (), (0, 1), dict(pairs), "home")


def test_replan_refuses_a_missing_home_or_a_blocked_robot():
    """home must be among the remaining points, and the robot's own cell must be free."""
    grid = Grid.from_rows(["....", "...."])
    with pytest.raises(PlanningError, match="home"):
        replan(grid, (), (0, 1), {"b": (1, 3)}, "home")
    with pytest.raises(PlanningError, match=r"\(0, 1\)"):
        replan(grid, [(0, 1)], (0, 1), {"home": (1, 3)}, "home")


@st.composite
def missions(draw):
    """A random grid with two to seven distinct free key points."""
    grid = draw(grids(max_side=12))
    free = [tuple(map(int, c)) for c in np.argwhere(~grid.blocked)]
    assume(len(free) >= 2)
    chosen = draw(st.permutations(free))[: draw(st.integers(2, min(7, len(free))))]
    return grid, {f"k{i}": c for i, c in enumerate(chosen)}


@settings(max_examples=60)
@given(missions(), st.sampled_from(["auto", "anneal", "nearest"]))
def test_random_routes_have_shortest_legs(case, method):
    """On random maps every leg of a plan or a replan is a valid shortest path, and the unreachable are named."""
    grid, points = case
    names = list(points)
    reachable = bfs(grid, points[names[0]])
    lost = [n for n in names if points[n] not in reachable]
    if lost:
        with pytest.raises(PlanningError):
            plan_route(mission(grid.to_rows(), points, names[0]), method=method)
    else:
        route = plan_route(mission(grid.to_rows(), points, names[0]), method=method)
        assert_legs_are_shortest(route, grid, points)
    here = points[names[-1]]
    rest = {n: points[n] for n in names[:-1]}
    again = replan(grid, (), here, rest, names[0], method=method)
    from_here = bfs(grid, here)
    assert again.unreachable == tuple(n for n in rest if rest[n] not in from_here)
    assert sorted(again.order) == sorted(n for n in rest if rest[n] in from_here)
    assert_legs_are_shortest(again, grid, {**rest, "here": here})


def test_a_tour_over_the_route_limit_is_refused_before_its_paths(monkeypatch):
    """A tour longer than MAX_ROUTE_CELLS is one PlanningError, for a plan and a replan, before any A*."""
    import btnav.planning.route as route_module

    monkeypatch.setattr(route_module, "MAX_ROUTE_CELLS", 10)
    monkeypatch.setattr(route_module, "astar", lambda *a, **k: pytest.fail("A* ran"))
    with pytest.raises(PlanningError, match="over the limit of 10"):
        plan_route(mission())
    with pytest.raises(PlanningError, match="over the limit of 10"):
        replan(Grid.from_rows(ROWS), (), (0, 0), {"C": (5, 9), "A": (0, 0)}, home="A")
