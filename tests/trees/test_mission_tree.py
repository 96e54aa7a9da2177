"""The whole mission tree, ticked with a kinematic robot writing only the DESIGN.md sensor keys."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from btnav import blackboard as bb
from btnav import testing
from btnav.formats.mission import Bearings, Mission
from btnav.runner.report import failure_reason
from btnav.testing import start_tree
from btnav.trees import create_mission_tree
from btnav.trees.mission import mission_visits
from tests.trees.kinematic import KinematicRobot

BEARINGS = Bearings(forward=352.0, right=83.5, backward=171.0, left=262.5)


def make_mission(rows: list[str], start: str = "home", **keypoints: tuple[int, int]) -> Mission:
    return testing.make_mission(rows, start=start, bearings=BEARINGS, **keypoints)


def names(root) -> list[str]:
    """The visits of a mission tree, in their current order."""
    return [c.name for c in mission_visits(root).children]


def test_tree_shape_follows_the_tour():
    """One Visit subtree per key point in tour order, home last, built from the named behaviours."""
    m = make_mission(["......", "......"], home=(1, 0), a=(0, 5), b=(1, 3))
    bb.reset(m)
    root = create_mission_tree(m)
    assert names(root)[-1] == "Visit home" and len(names(root)) == 3
    text = py_trees.display.ascii_tree(root)
    for part in (
        "Plan path to a",
        "Align heading",
        "Localise",
        "Relocalise",
        "Drive",
        "Wait for obstacle",
        "Try right",
        "Try left",
        "Try back",
        "Replan",
    ):
        assert part in text


def test_corridor_mission_tick_by_tick():
    """A clear corridor: visits in the planned order, home last, each cell driven once, no collision."""
    m = make_mission([".....", ".###.", "....."], home=(0, 0), far=(2, 4))
    root = start_tree(m)
    robot = KinematicRobot(m)
    # First tick: the robot faces forward and the first step is right (0, 1) or backward (1, 0): it turns.
    robot.write_sensors()
    root.tick_once()
    assert bb.get(bb.MOTION).action in ("left", "right")
    robot.act()
    robot.run(root)
    assert root.status == Status.SUCCESS
    assert bb.get(bb.VISITED) == ["far", "home"]
    assert bb.get(bb.CELL) == (0, 0)


def test_blocked_wait_right_free_replan():
    """An obstacle that stays: stop, wait, try right (free), replan around it, succeed."""
    m = make_mission(["......", "......", "......"], home=(1, 0), goal=(1, 5))
    root = start_tree(m)
    robot = KinematicRobot(m, obstacles={(1, 2): (0.0, 1e9)})
    robot.run(root)
    assert root.status == Status.SUCCESS
    assert bb.get(bb.VISITED) == ["goal", "home"]
    kinds = [e[1] for e in bb.get(bb.EVENTS)]
    assert "wait" in kinds and "replan" in kinds


def test_person_who_leaves_needs_no_replan():
    """A person who leaves within obstacle_wait_s: the robot waits and goes on the same way."""
    m = make_mission(["......"], home=(0, 0), goal=(0, 5))
    root = start_tree(m)
    robot = KinematicRobot(m, obstacles={(0, 3): (0.0, 6.0)})
    robot.run(root)
    assert root.status == Status.SUCCESS
    kinds = [e[1] for e in bb.get(bb.EVENTS)]
    assert "wait" in kinds and "replan" not in kinds


def run_until_recover(m: Mission, obstacles) -> tuple[KinematicRobot, py_trees.behaviour.Behaviour, list[str]]:
    """Run until the robot has looked around once; returns the Try behaviours' outcomes in order."""
    root = start_tree(m)
    robot = KinematicRobot(m, obstacles=obstacles)
    seen: list[str] = []
    for _ in range(3000):
        robot.write_sensors()
        root.tick_once()
        robot.act()
        for node in root.iterate():
            if node.name in ("Try right", "Try left", "Try back") and node.status in (Status.SUCCESS, Status.FAILURE):
                entry = f"{node.name}:{node.status.name}"
                if not seen or seen[-1] != entry:
                    seen.append(entry)
        if any(s.endswith("SUCCESS") for s in seen) or len(seen) >= 3:
            break
    return robot, root, seen


def test_right_blocked_then_left():
    """Right blocked by an obstacle: the robot tries left next and takes it."""
    m = make_mission(["...", "...", "..."], home=(2, 1), top=(0, 1))
    _, _, seen = run_until_recover(m, {(0, 1): (0, 1e9), (1, 2): (0, 1e9)})
    # Blocked going forward from (2, 1) at (1, 1)? No: (1, 1) is free; the robot reaches (1, 1), then (0, 1)...
    assert seen[:2] == ["Try right:FAILURE", "Try left:SUCCESS"]


def test_left_blocked_then_back():
    """Right and left blocked: the robot looks back, which is free."""
    m = make_mission(["...", "...", "..."], home=(2, 1), top=(0, 1))
    _, _, seen = run_until_recover(m, {(0, 1): (0, 1e9), (1, 2): (0, 1e9), (1, 0): (0, 1e9)})
    assert seen[:3] == ["Try right:FAILURE", "Try left:FAILURE", "Try back:SUCCESS"]


def test_all_blocked_retries_then_fails_with_reason():
    """Every way blocked: the robot retries until mission_timeout_s, then the mission fails naming the cell."""
    base = make_mission(["...", "...", "..."], home=(1, 1), top=(0, 1))
    from dataclasses import replace

    m = replace(base, behaviour=replace(base.behaviour, mission_timeout_s=60.0))
    root = start_tree(m)
    robot = KinematicRobot(m, obstacles={c: (0, 1e9) for c in [(0, 1), (1, 0), (1, 2), (2, 1)]})
    robot.run(root, max_ticks=20000)
    assert root.status == Status.FAILURE
    assert robot.t >= 60.0
    reason = failure_reason(root)
    assert "(1, 1)" in reason and "timeout" in reason
    assert bb.get(bb.MOTION) == bb.STOP


def test_replan_reorders_the_remaining_visits():
    """A blockage on the way to the first key point makes the other one nearer; the tree follows the new order."""
    m = make_mission([".......", ".#####.", "......."], home=(0, 3), a=(0, 6), b=(2, 3))
    root = start_tree(m)
    first = names(root)[0].removeprefix("Visit ")
    other = "b" if first == "a" else "a"
    robot = KinematicRobot(m)
    robot.write_sensors()
    root.tick_once()
    robot.obstacles = {bb.get(bb.LEG)[2]: (0.0, 1e9)}  # the robot gets one cell along its first leg
    robot.run(root)
    assert root.status == Status.SUCCESS
    assert bb.get(bb.VISITED) == [other, first, "home"]
    assert names(root) == [f"Visit {other}", f"Visit {first}", "Visit home"]


def test_dead_compass_fails_the_mission_with_the_motors_stopped():
    """A compass that never answers: the mission fails with 'compass unreadable' and a stop command."""
    m = make_mission(["....."], home=(0, 0), goal=(0, 4))
    root = start_tree(m)
    for i in range(100):
        bb.put(bb.NOW_S, i * 0.1)
        bb.put(bb.HEADING_DEG, None)
        root.tick_once()
        if root.status == Status.FAILURE:
            break
    assert root.status == Status.FAILURE
    assert "compass unreadable" in failure_reason(root)
    assert bb.get(bb.MOTION) == bb.STOP


@pytest.mark.parametrize("turn_step_deg", [1.0, 5.0, 10.0, 30.0])
@pytest.mark.parametrize("ticks_per_tick", [1, 10, 60])
def test_a_coarse_fake_robot_still_completes_the_mission(turn_step_deg, ticks_per_tick):
    """A test robot that turns a fixed step and drives a fixed count of encoder ticks per tick completes the tour."""
    from btnav.formats.mission import load_mission
    from tests.helpers import MISSIONS

    m = load_mission(MISSIONS / "paper.yaml")
    root = start_tree(m)
    step_cm = ticks_per_tick / m.ticks_per_cell * m.cell_size_cm
    KinematicRobot(m, turn_step_deg=turn_step_deg, step_cm=step_cm).run(root, max_ticks=20000)
    assert root.status == Status.SUCCESS, failure_reason(root)
    assert sorted(bb.get(bb.VISITED)) == sorted(m.keypoints) and bb.get(bb.VISITED)[-1] == "home"
    assert bb.get(bb.CELL) == m.start_cell


def test_a_robot_whose_ultrasonic_never_sees_the_map_ends_in_a_named_failure():
    """Nothing ever in range, on a floor whose walls are near: the robot cannot be sure of any key point, so
    it fails saying so instead of claiming one or sweeping for ever."""
    from btnav.formats.mission import load_mission
    from tests.helpers import MISSIONS

    m = load_mission(MISSIONS / "paper.yaml")
    root = start_tree(m)
    robot = KinematicRobot(m)
    robot.range_cm = lambda: 400.0  # type: ignore[method-assign]
    robot.run(root, max_ticks=20000)
    assert root.status == Status.FAILURE
    assert "unsure at" in failure_reason(root) and bb.get(bb.MOTION) == bb.STOP
