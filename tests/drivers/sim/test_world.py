"""The simulated world: pose, time, collisions, ground truth, determinism and the protocol parts."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from btnav.drivers.base import Clock, Compass, Motors, Rangefinder, WheelEncoders
from btnav.drivers.sim import SimWorld, build_sim_drivers
from btnav.formats.scenario import Kidnap, Obstacle, Scenario, SimRobotConfig, load_scenario
from btnav.motion import Motion
from btnav.planning.grid import Grid
from tests.drivers.sim.common import CELL, OPEN, QUIET, make_drivers, make_mission, quiet, run, world_of
from tests.helpers import MISSIONS


def test_pose_starts_at_the_start_cell_centre_facing_start_facing() -> None:
    """The robot starts at the centre of the start cell with the heading of start_facing."""
    world = world_of(make_drivers(make_mission(home=(4, 1), facing="right")))
    assert world.pose() == pytest.approx((1.5 * CELL, 4.5 * CELL, 90.0))
    assert world.cell() == (4, 1)
    assert world.now_s() == 0.0


def test_a_resume_overrides_the_start_cell_and_facing() -> None:
    """start_cell and start_facing passed to the world replace the mission's."""
    world = SimWorld(make_mission(), Scenario(robot=QUIET), start_cell=(2, 3), start_facing="left")
    assert world.pose() == pytest.approx((3.5 * CELL, 2.5 * CELL, 270.0))


def test_driving_one_cell_moves_one_cell_and_counts_ticks_per_cell() -> None:
    """Forward at PWM 0.6 for one cell's time (speed 100 cm/s x 0.6) ends in the next cell's centre."""
    mission = make_mission()
    drivers = make_drivers(mission)
    run(drivers, Motion("forward", 0.6), CELL / 60.0)
    world = world_of(drivers)
    assert world.cell() == (4, 2)
    assert world.pose() == pytest.approx((2.5 * CELL, 4.5 * CELL, 0.0))
    left, right = drivers.encoders.ticks()
    assert abs(left - mission.ticks_per_cell) <= 1 and abs(right - mission.ticks_per_cell) <= 1


def test_wait_until_the_past_is_a_no_op() -> None:
    """Waiting for a time already past changes nothing."""
    drivers = make_drivers()
    run(drivers, Motion("forward", 0.6), 0.5)
    pose = world_of(drivers).pose()
    drivers.clock.wait_until(0.2)
    assert drivers.clock.now_s() == 0.5
    assert world_of(drivers).pose() == pose


def test_a_different_ground_truth_shape_is_rejected() -> None:
    """A scenario world of another shape than the mission map raises ValueError naming both shapes."""
    with pytest.raises(ValueError, match=r"3 x 6 .* 6 x 6"):
        SimWorld(make_mission(), Scenario(world=Grid.from_rows(["......"] * 3)))


def test_the_scenario_world_is_the_ground_truth() -> None:
    """A wall only in the scenario world stops the ultrasonic and the robot."""
    world_rows = list(OPEN)
    world_rows[3] = "..#..."
    drivers = make_drivers(world=Grid.from_rows(world_rows))
    assert drivers.rangefinder.range_cm() == pytest.approx(1.5 * CELL)


def test_driving_into_a_wall_stops_at_the_boundary_and_counts() -> None:
    """The robot's centre stops on the wall's boundary, inside its own cell, and the collision counts."""
    rows = ["......", "......", "......", "..#...", "......", "......"]
    drivers = make_drivers(make_mission(rows, home=(4, 2)))
    world = world_of(drivers)
    run(drivers, Motion("forward", 0.6), 2.0)
    assert world.collided and world.collisions == 1
    assert world.cell() == (4, 2)
    assert world.pose()[1] == pytest.approx(4 * CELL)
    assert world.motion.action == "stop"
    assert drivers.encoders.ticks()[0] == math.floor(0.5 * CELL / 20.4 * 20)
    assert drivers.rangefinder.range_cm() == pytest.approx(0.0, abs=1e-5)


def test_driving_into_a_moving_obstacle_collides() -> None:
    """A cell that appears in front of the moving robot stops it and counts."""
    drivers = make_drivers(obstacles=(Obstacle(walk=((4, 2),), from_s=0.2),))
    world = world_of(drivers)
    run(drivers, Motion("forward", 0.6), 2.0)
    assert world.collided and world.collisions == 1
    assert world.cell() == (5, 2)
    assert world.pose()[1] == pytest.approx(5 * CELL)


def test_driving_off_the_map_is_a_collision() -> None:
    """The map edge stops the robot like a wall."""
    drivers = make_drivers(make_mission(home=(0, 0), facing="left"))
    world = world_of(drivers)
    run(drivers, Motion("forward", 1.0), 1.0)
    assert world.collided and world.collisions == 1
    assert world.cell() == (0, 0) and world.pose()[0] == pytest.approx(0.0, abs=1e-5)


def noisy_readings(seed: int) -> list[object]:
    robot = SimRobotConfig(compass_noise_deg=1.0, range_noise_cm=2.0, range_dropout=0.2, drift_cm_per_m=8)
    walker = Obstacle(walk=((1, 0), (1, 1), (1, 2), (1, 3)), from_s=0.5, step_s=0.7)
    drivers = build_sim_drivers(make_mission(), Scenario(robot=robot, obstacles=(walker,)), seed=seed)
    out: list[object] = []
    for k, motion in enumerate([Motion("forward", 0.6), Motion("right", 0.3), Motion("forward", 0.4)] * 4):
        drivers.motors.apply(motion)
        drivers.clock.wait_until(0.35 * (k + 1))
        out.append((drivers.compass.heading_deg(), drivers.rangefinder.range_cm(), drivers.encoders.ticks()))
        out.append(world_of(drivers).pose())
    return out


def test_the_same_seed_gives_identical_readings() -> None:
    """Two worlds with one seed and one call sequence read bit-identical values."""
    assert noisy_readings(7) == noisy_readings(7)


def test_a_different_seed_gives_different_noise() -> None:
    """Another seed gives other noise."""
    assert noisy_readings(7) != noisy_readings(8)


def test_build_sim_drivers_gives_protocol_drivers_and_the_world() -> None:
    """Every part satisfies its protocol and ``world`` exposes the telemetry."""
    drivers = make_drivers()
    assert isinstance(drivers.compass, Compass)
    assert isinstance(drivers.rangefinder, Rangefinder)
    assert isinstance(drivers.encoders, WheelEncoders)
    assert isinstance(drivers.motors, Motors)
    assert isinstance(drivers.clock, Clock)
    world = world_of(drivers)
    assert (world.collisions, world.collided, world.obstacle_cells()) == (0, False, set())
    drivers.motors.apply(Motion("forward", 0.5))
    drivers.close()
    assert world.motion.action == "stop"


commands = st.lists(
    st.tuples(
        st.sampled_from(["forward", "forward", "left", "right", "stop"]),
        st.floats(0.05, 1.0),
        st.floats(0.01, 3.0),
    ),
    min_size=1,
    max_size=12,
)


@settings(max_examples=60, deadline=None)
@given(
    blocked=st.sets(st.tuples(st.integers(0, 5), st.integers(0, 5)), max_size=12),
    steps=commands,
    drift=st.floats(0.0, 30.0),
    seed=st.integers(0, 2**16),
)
def test_the_robot_centre_never_enters_a_blocked_cell(
    blocked: set[tuple[int, int]], steps: list[tuple[str, float, float]], drift: float, seed: int
) -> None:
    """Whatever it is told, the robot's centre stays on the map, out of blocked cells, in the cell it reports."""
    blocked.discard((5, 2))
    rows = ["".join("#" if (r, c) in blocked else "." for c in range(6)) for r in range(6)]
    walker = Obstacle(walk=((2, 0), (2, 1), (2, 2), (2, 3), (2, 4)), from_s=0.5, step_s=0.4)
    robot = SimRobotConfig(drift_cm_per_m=drift, encoder_slip=0.1)
    drivers = build_sim_drivers(make_mission(rows), Scenario(robot=robot, obstacles=(walker,)), seed=seed)
    world = world_of(drivers)
    collisions = 0
    for action, pwm, duration in steps:
        run(drivers, Motion(action, pwm), drivers.clock.now_s() + duration, hz=10.0)  # type: ignore[arg-type]
        x, y, theta = world.pose()
        cell = world.cell()
        assert cell == (math.floor(y / CELL), math.floor(x / CELL))
        assert 0 <= cell[0] < 6 and 0 <= cell[1] < 6
        assert cell not in blocked and cell not in world.obstacle_cells()
        assert 0.0 <= theta < 360.0
        assert world.collisions >= collisions
        collisions = world.collisions


def test_pose_rc_is_in_cell_units_centred_on_cells() -> None:
    """pose_rc gives (row, col, theta) with cell (r, c) centred at (r, c), what traces record as true_pose."""
    drivers = make_drivers(make_mission(home=(4, 1), facing="right"))
    world = world_of(drivers)
    assert world.pose_rc() == pytest.approx((4.0, 1.0, 90.0))
    run(drivers, Motion("forward", 0.5), CELL / 100.0)  # half a cell to the right
    assert world.pose_rc() == pytest.approx((4.0, 1.5, 90.0))


def paper_robot_readings(seed: int) -> list[object]:
    """Readings and poses of a run of mixed commands with every imperfection of the paper-robot profile."""
    mission = make_mission()
    scenario = load_scenario(MISSIONS / "scenarios" / "paper-robot.yaml", mission)
    walker = Obstacle(walk=((1, 0), (1, 1), (1, 2), (1, 3)), from_s=0.5, step_s=0.7)
    drivers = build_sim_drivers(mission, Scenario(robot=scenario.robot, obstacles=(walker,)), seed=seed)
    out: list[object] = []
    for k, motion in enumerate([Motion("forward", 0.6), Motion("right", 0.3), Motion("stop"), Motion("left", 0.4)] * 3):
        run(drivers, motion, 0.35 * (k + 1))
        out.append((drivers.compass.heading_deg(), drivers.rangefinder.range_cm(), drivers.encoders.ticks()))
        out.append(world_of(drivers).pose())
    return out


def test_the_same_seed_gives_identical_readings_with_every_imperfection() -> None:
    """With dead band, coast, spread, creep, field, rates, pings and miscounts on, one seed is one run."""
    assert paper_robot_readings(3) == paper_robot_readings(3)
    assert paper_robot_readings(3) != paper_robot_readings(4)


@settings(max_examples=40, deadline=None)
@given(
    blocked=st.sets(st.tuples(st.integers(0, 5), st.integers(0, 5)), max_size=12),
    steps=commands,
    robot=st.fixed_dictionaries(
        {
            "drift_cm_per_m": st.floats(0.0, 50.0),
            "accel_cm_s2": st.sampled_from([0.0, 50.0, 400.0, 5000.0]),
            "dead_band_pwm": st.floats(0.0, 0.5),
            "drive_spread": st.floats(0.0, 0.2),
            "turn_creep_cm": st.floats(0.0, 20.0),
            "encoder_slip": st.floats(0.0, 0.3),
        }
    ),
    seed=st.integers(0, 2**16),
)
def test_no_imperfection_lets_the_robot_into_a_blocked_cell(
    blocked: set[tuple[int, int]], steps: list[tuple[str, float, float]], robot: dict[str, float], seed: int
) -> None:
    """With coasting, creeping, drifting wheels the centre still stays on the map and out of blocked cells."""
    blocked.discard((5, 2))
    rows = ["".join("#" if (r, c) in blocked else "." for c in range(6)) for r in range(6)]
    drivers = build_sim_drivers(make_mission(rows), Scenario(robot=SimRobotConfig(**robot)), seed=seed)  # type: ignore[arg-type]
    world = world_of(drivers)
    for action, pwm, duration in steps:
        run(drivers, Motion(action, pwm), drivers.clock.now_s() + duration, hz=10.0)  # type: ignore[arg-type]
        x, y, theta = world.pose()
        cell = world.cell()
        assert cell == (math.floor(y / CELL), math.floor(x / CELL))
        assert cell not in blocked and 0 <= cell[0] < 6 and 0 <= cell[1] < 6
        assert 0.0 <= theta < 360.0


def test_a_world_can_start_at_a_resumed_runs_time() -> None:
    """start_s starts the clock there: people stand where their schedule put them, samples and pings go on
    from it, and kidnaps before it (the earlier run's) are dropped."""
    walker = Obstacle(walk=((0, 0), (0, 1), (0, 2)), from_s=0.0, to_s=500.0, step_s=1.0)
    kidnaps = (Kidnap(kind="kidnap", at_s=50.0, cell=(0, 5)), Kidnap(kind="kidnap", at_s=150.0, cell=(1, 5)))
    robot = quiet(compass_rate_hz=15, range_ping_s=0.06, range_median_of=3)
    drivers = build_sim_drivers(
        make_mission(), Scenario(robot=robot, obstacles=(walker,), kidnaps=kidnaps), start_s=100.0
    )
    world = world_of(drivers)
    assert world.now_s() == 100.0 and world.obstacle_cells() == {(0, 2)}
    run(drivers, Motion("right", 0.5), 101.0)
    assert drivers.compass.heading_deg() == pytest.approx(90.0, abs=6.0)  # sampled within 1/15 s of 101 s
    drivers.motors.stop()
    drivers.clock.wait_until(149.0)
    assert world.cell() == (5, 2)
    drivers.clock.wait_until(150.0)
    assert world.cell() == (1, 5)
