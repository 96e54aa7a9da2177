"""Moving obstacles of the simulated world: people standing and walking, waiting for the robot."""

from __future__ import annotations

import pytest

from btnav.formats.scenario import Obstacle
from btnav.motion import Motion
from tests.drivers.sim.common import CELL, make_drivers, make_mission, run, world_of


def test_a_fixed_obstacle_appears_and_disappears_on_schedule() -> None:
    """A cell from 1 s to 3 s is there only in that window, and the ultrasonic sees it."""
    drivers = make_drivers(obstacles=(Obstacle(walk=((3, 2),), from_s=1.0, to_s=3.0),))
    world = world_of(drivers)
    seen = {}
    for t in (0.5, 1.0, 2.9, 3.0, 10.0):
        drivers.clock.wait_until(t)
        seen[t] = (world.obstacle_cells(), drivers.rangefinder.range_cm())
    assert seen[0.5] == (set(), pytest.approx(5.5 * CELL))
    assert seen[1.0] == ({(3, 2)}, pytest.approx(1.5 * CELL))
    assert seen[2.9][0] == {(3, 2)}
    assert seen[3.0][0] == set() and seen[10.0][0] == set()


def test_a_walker_steps_every_step_s_and_leaves_the_map() -> None:
    """A walker steps one cell every step_s and is gone one step after its last cell."""
    walk = ((0, 0), (0, 1), (0, 2))
    world = world_of(make_drivers(obstacles=(Obstacle(walk=walk, from_s=2.0, step_s=1.0),)))
    cells = []
    for t in (1.9, 2.0, 2.9, 3.0, 4.5, 5.0):
        world.advance_to(t)
        cells.append(world.obstacle_cells())
    assert cells == [set(), {(0, 0)}, {(0, 0)}, {(0, 1)}, {(0, 2)}, set()]


def test_a_walker_with_to_s_stays_on_its_last_cell_until_then() -> None:
    """With to_s a walker waits on its last cell until to_s."""
    walk = ((0, 0), (0, 1))
    world = world_of(make_drivers(obstacles=(Obstacle(walk=walk, from_s=0.0, to_s=6.0, step_s=1.0),)))
    world.advance_to(5.9)
    assert world.obstacle_cells() == {(0, 1)}
    world.advance_to(6.0)
    assert world.obstacle_cells() == set()


def test_a_walker_waits_while_the_robot_is_in_its_next_cell() -> None:
    """A walker due to step into the robot's cell waits until the robot's body is clear of it (its later
    steps shift by the wait)."""
    walk = ((2, 0), (2, 1), (2, 2), (2, 3))
    drivers = make_drivers(
        make_mission(home=(2, 2), facing="backward"), obstacles=(Obstacle(walk=walk, from_s=0.0, step_s=1.0),)
    )
    world = world_of(drivers)
    drivers.clock.wait_until(3.0)
    assert world.obstacle_cells() == {(2, 1)}
    run(drivers, Motion("forward", 0.6), 3.55)  # the centre left (2, 2) at 3 + 30.48 / 60 s ...
    assert world.cell() == (3, 2)
    assert world.obstacle_cells() == {(2, 1)}  # ... but the body still reaches back into it
    run(drivers, Motion("forward", 0.6), 3.8)  # 17.5 cm past the edge: more than BODY_RADIUS_CM
    stepped_at = 3.8
    assert world.obstacle_cells() == {(2, 2)}
    drivers.motors.stop()
    drivers.clock.wait_until(stepped_at + 0.99)
    assert world.obstacle_cells() == {(2, 2)}
    drivers.clock.wait_until(stepped_at + 1.01)
    assert world.obstacle_cells() == {(2, 3)}
    drivers.clock.wait_until(stepped_at + 2.01)
    assert world.obstacle_cells() == set()


def test_an_obstacle_never_appears_in_the_robots_cell() -> None:
    """A fixed obstacle due in the robot's cell appears only once the robot has left it."""
    drivers = make_drivers(obstacles=(Obstacle(walk=((5, 2),), from_s=1.0),))
    world = world_of(drivers)
    drivers.clock.wait_until(2.0)
    assert world.obstacle_cells() == set()
    run(drivers, Motion("forward", 0.6), 3.0)
    assert world.cell() == (4, 2)
    assert world.obstacle_cells() == {(5, 2)}
    assert not world.collided
