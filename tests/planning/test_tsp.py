"""Tours: exact is optimal, anneal is deterministic and never worse than nearest, unreachable is refused."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.tsplib import TSPLIB_DIR, read_instance
from btnav.errors import PlanningError
from btnav.planning import UNREACHABLE, Tour, solve_tour
from btnav.planning.tsp import EXACT_MAX_POINTS, tour_length
from tests.planning.reference import brute_force, symmetric_matrices

METHODS = ("exact", "anneal", "nearest", "auto")
needs_tsplib = pytest.mark.skipif(not TSPLIB_DIR.is_dir(), reason=f"TSPLIB data not found at {TSPLIB_DIR}")


@st.composite
def problems(draw, max_n: int = 8):
    """A random matrix with a start and, half the time, a different end for an open path."""
    dist = draw(symmetric_matrices(max_n=max_n))
    n = len(dist)
    start = draw(st.integers(0, n - 1))
    others = [i for i in range(n) if i != start]
    end = draw(st.one_of(st.none(), st.sampled_from(others))) if others else None
    return dist, start, end


def assert_tour_shape(tour: Tour, n: int, start: int, end: int | None) -> None:
    """A tour visits every index once, starting at start and, when open, ending at end."""
    assert sorted(tour.order) == list(range(n))
    assert tour.order[0] == start
    if end is not None:
        assert tour.order[-1] == end


@given(problems())
def test_exact_equals_brute_force(problem):
    """Held-Karp finds the brute-force optimum for closed tours and open paths up to 8 points."""
    dist, start, end = problem
    tour = solve_tour(dist, start, method="exact", end=end)
    assert tour.length == brute_force(dist, start, end)
    assert tour.optimal and tour.method == "exact"
    assert tour.length == tour_length(dist, tour.order, closed=end is None)


@given(problems(max_n=12), st.sampled_from(METHODS))
def test_order_is_a_permutation_from_start(problem, method):
    """Every method returns each index exactly once, from start, ending at end for an open path."""
    dist, start, end = problem
    tour = solve_tour(dist, start, method=method, end=end)
    assert_tour_shape(tour, len(dist), start, end)
    assert isinstance(tour.length, int)


@settings(max_examples=50)
@given(problems(max_n=20), st.integers(0, 2**16))
def test_anneal_never_longer_than_nearest(problem, seed):
    """The annealer starts from the nearest-neighbour tour and keeps its best, so it is never longer."""
    dist, start, end = problem
    annealed = solve_tour(dist, start, method="anneal", seed=seed, end=end)
    nearest = solve_tour(dist, start, method="nearest", end=end)
    assert annealed.length <= nearest.length


@settings(max_examples=30)
@given(problems(max_n=25), st.integers(0, 2**16))
def test_same_seed_same_tour(problem, seed):
    """Without a time limit the annealer is deterministic: the same seed gives the same tour."""
    dist, start, end = problem
    first = solve_tour(dist, start, method="anneal", seed=seed, end=end)
    assert solve_tour(dist, start, method="anneal", seed=seed, end=end) == first


@settings(max_examples=30)
@given(problems(max_n=9))
def test_anneal_finds_the_optimum_of_small_problems(problem):
    """On up to 9 points the annealer's budget is enough to reach the proven optimum."""
    dist, start, end = problem
    assert solve_tour(dist, start, method="anneal", end=end).length == brute_force(dist, start, end)


def test_exact_refuses_more_than_its_limit():
    """Held-Karp on 17 points raises a PlanningError that names the limit of 16."""
    dist = np.ones((EXACT_MAX_POINTS + 1, EXACT_MAX_POINTS + 1), dtype=int)
    with pytest.raises(PlanningError, match=str(EXACT_MAX_POINTS)):
        solve_tour(dist, method="exact")


def test_auto_is_exact_up_to_twelve_points():
    """auto proves the optimum for 12 points and anneals 13 (an open path of 13 still gets exact)."""
    rng = np.random.default_rng(7)
    for n, end, method in ((12, None, "exact"), (13, None, "anneal"), (13, 5, "exact"), (14, 5, "anneal")):
        xy = rng.integers(0, 50, (n, 2))
        dist = np.abs(xy[:, None] - xy[None]).sum(-1)
        assert solve_tour(dist, method="auto", end=end).method == method


@pytest.mark.parametrize("method", METHODS)
def test_unreachable_pair_is_refused(method):
    """A pair marked UNREACHABLE is never used: every method raises PlanningError naming it."""
    dist = np.array([[0, 3, 4], [3, 0, UNREACHABLE], [4, UNREACHABLE, 0]])
    with pytest.raises(PlanningError, match="1-2"):
        solve_tour(dist, method=method)


@pytest.mark.parametrize("method", METHODS)
def test_one_and_two_points(method):
    """One point is a tour of length 0; two points go there and back, or there for a path."""
    for end in (None, 0):
        one = solve_tour(np.zeros((1, 1), dtype=int), method=method, end=end)
        assert one.order == (0,) and one.length == 0 and one.optimal
    two = np.array([[0, 5], [5, 0]])
    assert solve_tour(two, method=method).length == 10
    assert solve_tour(two, method=method, end=1).length == 5
    assert solve_tour(two, start=1, method=method).order == (1, 0)


def test_float_matrix_gives_a_float_length():
    """Float distances work too and give a float length."""
    xy = np.random.default_rng(3).random((9, 2))
    dist = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))
    for method in ("exact", "anneal", "nearest"):
        tour = solve_tour(dist, method=method)
        assert isinstance(tour.length, float)
        assert tour.length == pytest.approx(tour_length(dist, tour.order, closed=True))
    assert solve_tour(dist, method="anneal").length == pytest.approx(solve_tour(dist, method="exact").length)


def test_bad_input_is_refused():
    """A non-square or asymmetric matrix, a start off the matrix, end == start or an unknown method raise."""
    sym = np.array([[0, 1, 2], [1, 0, 3], [2, 3, 0]])
    for kwargs in ({"start": 3}, {"end": 0}, {"method": "genetic"}):
        with pytest.raises(PlanningError):
            solve_tour(sym, **kwargs)
    with pytest.raises(PlanningError):
        solve_tour(np.zeros((2, 3)))
    with pytest.raises(PlanningError):
        solve_tour(np.array([[0, 1], [2, 0]]))


def test_time_limit_still_gives_a_full_tour():
    """Even a time limit too short for a single kick returns a complete tour no longer than nearest."""
    xy = np.random.default_rng(5).integers(0, 100, (40, 2))
    dist = np.abs(xy[:, None] - xy[None]).sum(-1)
    tour = solve_tour(dist, start=3, method="anneal", time_limit_s=1e-9)
    assert_tour_shape(tour, 40, 3, None)
    assert tour.length <= solve_tour(dist, start=3, method="nearest").length


@needs_tsplib
@pytest.mark.parametrize("name", ["burma14", "ulysses16"])
def test_exact_proves_tsplib_optimum(name):
    """Held-Karp reproduces the published optimum of burma14 and ulysses16 and says it is proven."""
    instance = read_instance(TSPLIB_DIR / f"{name}.tsp")
    tour = solve_tour(instance.dist, method="exact")
    assert tour.length == instance.optimum and tour.optimal


@needs_tsplib
@pytest.mark.parametrize("name", ["burma14", "gr17", "ulysses22", "bays29"])
def test_anneal_hits_tsplib_optimum(name):
    """The annealer's fixed budget reaches the published optimum of small TSPLIB instances."""
    instance = read_instance(TSPLIB_DIR / f"{name}.tsp")
    tour = solve_tour(instance.dist, method="anneal", seed=1)
    assert tour.length == instance.optimum and not tour.optimal
