"""MissionSequence's invariants: done visits stay first, pending ones follow /mission/remaining, a
running visit that is no longer first is stopped, and the tick stays O(1)."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from btnav import blackboard as bb
from btnav.testing import make_mission, start_tree
from btnav.trees.mission import MissionSequence, mission_visits

MISSION = make_mission(["......", "......"], home=(1, 0), a=(0, 5), b=(1, 3), c=(0, 2))


@pytest.fixture
def root() -> py_trees.behaviour.Behaviour:
    return start_tree(MISSION)


def order(visits: MissionSequence) -> list[str]:
    return [c.name.removeprefix("Visit ") for c in visits.children]


def test_pending_visits_follow_a_new_remaining_list(root):
    """Writing a new /mission/remaining reorders the pending visits before the next tick; home stays last."""
    visits = mission_visits(root)
    root.tick_once()
    first = order(visits)[0]
    others = [n for n in order(visits) if n not in (first, "home")]
    bb.put(bb.REMAINING, [*reversed(others), first, "home"])
    root.tick_once()
    assert order(visits) == [*reversed(others), first, "home"]
    assert visits.current_child is visits.children[0]


def test_a_running_visit_no_longer_first_is_stopped(root):
    """The visit that was running when the order changed is stopped (INVALID), and the new first runs."""
    visits = mission_visits(root)
    root.tick_once()
    running = visits.current_child
    assert running is not None and running.status == Status.RUNNING
    rest = [n for n in order(visits) if n != visits.target(running) and n != "home"]
    bb.put(bb.REMAINING, [*rest, visits.target(running), "home"])
    root.tick_once()
    assert running.status == Status.INVALID
    assert visits.current_child is visits.children[0] and visits.children[0].status == Status.RUNNING


def test_done_visits_stay_first_and_untouched(root):
    """A visit that succeeded keeps its place at the front whatever the new order says."""
    visits = mission_visits(root)
    root.tick_once()
    done = visits.children[0]
    done.stop(Status.SUCCESS)
    visits.current_child = visits.children[1]
    pending = order(visits)[1:]
    bb.put(bb.REMAINING, [*reversed(pending[:-1]), "home"])
    root.tick_once()
    assert visits.children[0] is done and done.status == Status.SUCCESS
    assert order(visits)[1:] == [*reversed(pending[:-1]), "home"]


def test_the_same_list_object_costs_no_reordering(root, monkeypatch):
    """Ticking with the remaining list unchanged (the same object) never sorts the visits."""
    visits = mission_visits(root)
    root.tick_once()
    root.tick_once()
    calls = []
    monkeypatch.setattr("btnav.trees.visits.sorted", lambda *a, **k: calls.append(1) or sorted(*a, **k), raising=False)
    for _ in range(20):
        root.tick_once()
    assert calls == [] and visits.status == Status.RUNNING
