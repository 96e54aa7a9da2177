"""The simulated drive: wheel speeds from PWM (dead band, acceleration, gain mismatch), slip, spread, creep."""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

import pytest

from btnav.drivers.sim import build_sim_drivers
from btnav.drivers.sim.kinematics import DRIFT_RUN_CM, drift_curvature
from btnav.formats.scenario import Scenario, SimRobotConfig, load_scenario
from btnav.motion import STOP, Motion
from tests.drivers.sim.common import CELL, make_drivers, make_mission, quiet, run, world_of
from tests.helpers import MISSIONS


def test_a_turn_in_place_moves_the_wheels_in_opposite_directions() -> None:
    """Turning left runs the left wheel backward and the right one forward by the track's arc."""
    drivers = make_drivers()
    run(drivers, Motion("left", 0.5), 1.0)  # 90 degrees
    arc_ticks = 7.5 * math.pi / 2 / 20.4 * 20
    left, right = drivers.encoders.ticks()
    assert left == -math.ceil(arc_ticks)
    assert right == math.floor(arc_ticks)
    assert world_of(drivers).pose()[:2] == pytest.approx((2.5 * CELL, 5.5 * CELL))


def test_slip_moves_the_body_less_than_the_encoders_count() -> None:
    """With 20 % slip the body covers 80 % of the wheel travel the encoders report."""
    drivers = make_drivers(robot=SimRobotConfig(compass_noise_deg=0, range_noise_cm=0, encoder_slip=0.2))
    run(drivers, Motion("forward", 0.5), 1.0)
    moved = 5.5 * CELL - world_of(drivers).pose()[1]
    wheel_cm = drivers.encoders.ticks()[0] / 20 * 20.4
    assert moved == pytest.approx(40.0)
    assert wheel_cm == pytest.approx(50.0, abs=1.1)


def test_drift_veers_a_50_cm_run_sideways_and_turns_the_heading() -> None:
    """Drift of 10 cm/m puts a 50 cm run 5 cm to one side, turns the heading and unbalances the wheels."""
    drivers = make_drivers(robot=quiet(drift_cm_per_m=10))
    world = world_of(drivers)
    run(drivers, Motion("forward", 0.6), 50.0 / 60.0)  # 50 cm of arc
    x, _, theta = world.pose()
    side = x - 2.5 * CELL
    assert abs(side) == pytest.approx(5.0, rel=1e-6)
    turned = (theta + 180.0) % 360.0 - 180.0
    assert turned * side > 0 and abs(turned) > 5.0
    left, right = drivers.encoders.ticks()
    assert (left - right) * side > 0


def turn_readings(hz: float, target: float = 90.0, tolerance: float = 2.0) -> list[float]:
    """Bang-bang turn toward ``target`` at PWM 0.3 (54 °/s), stopping when a reading is within tolerance."""
    drivers = make_drivers()
    readings = [drivers.compass.heading_deg()]
    for k in range(1, int(3 * hz)):
        error = (target - readings[-1] + 180.0) % 360.0 - 180.0
        if abs(error) <= tolerance:
            break
        drivers.motors.apply(Motion("right" if error > 0 else "left", 0.3))
        drivers.clock.wait_until(k / hz)
        readings.append(drivers.compass.heading_deg())
    return readings


def test_a_fast_turn_at_a_low_tick_rate_overshoots_the_band() -> None:
    """At 5 Hz a 54 °/s turn moves 10.8° a tick and jumps over the ±2° band; at 50 Hz it lands in it."""
    slow = turn_readings(5.0)
    crossing = next(i for i, r in enumerate(slow) if r > 90.0)
    assert slow[crossing - 1] < 88.0 and slow[crossing] > 92.0
    assert slow[crossing] - slow[crossing - 1] == pytest.approx(10.8)
    fast = turn_readings(50.0)
    assert abs(fast[-1] - 90.0) <= 2.0 and max(fast) <= 92.0


@pytest.mark.parametrize(("drift", "sideways_cm"), [(6.0, 3.0), (16.0, 8.0)])
def test_the_paper_drift_range_gives_3_to_8_cm_off_the_line_per_50_cm(drift: float, sideways_cm: float) -> None:
    """The ends of the documented 6-16 cm/m put a 50 cm run at PWM 0.6 3 and 8 cm off the line (the paper)."""
    drivers = make_drivers(make_mission(["......"] * 8, home=(7, 2)), robot=quiet(drift_cm_per_m=drift))
    run(drivers, Motion("forward", 0.6), DRIFT_RUN_CM / 60.0)
    x, _, _ = world_of(drivers).pose()
    assert abs(x - 2.5 * CELL) == pytest.approx(sideways_cm, rel=1e-6)


def test_the_paper_robot_drives_a_50_cm_command_3_to_8_cm_off_the_line() -> None:
    """The paper-robot profile, driving the ticks of 50 cm at PWM 0.6 and stopping, ends 3-8 cm off the line."""
    mission = make_mission(["......"] * 8, home=(7, 2))
    robot = load_scenario(MISSIONS / "scenarios" / "paper-robot.yaml", mission).robot
    target = 50.0 / mission.robot.wheel_circumference_cm * mission.robot.counts_per_rev
    for seed in range(12):
        drivers = build_sim_drivers(mission, Scenario(robot=robot), seed=seed)
        drivers.motors.apply(Motion("forward", 0.6))
        t = 0.0
        while sum(drivers.encoders.ticks()) / 2 < target:
            t += 0.05
            drivers.clock.wait_until(t)
        drivers.motors.apply(STOP)
        drivers.clock.wait_until(t + 1.0)
        x, y, _ = world_of(drivers).pose()
        assert 3.0 <= abs(x - 2.5 * CELL) <= 8.0
        assert 45.0 <= 7.5 * CELL - y <= 56.0


def test_drift_curvature_inverts_the_sideways_figure() -> None:
    """The curvature found for a figure gives that figure back over the run, and none for no drift."""
    kappa = drift_curvature(11.0)
    assert (1.0 - math.cos(kappa * DRIFT_RUN_CM)) / kappa == pytest.approx(5.5, rel=1e-9)
    assert drift_curvature(0.0) == 0.0


def test_a_wheel_in_the_dead_band_does_not_turn() -> None:
    """At or below dead_band_pwm nothing moves; above it the speed grows linearly to full at PWM 1."""
    drivers = make_drivers(robot=quiet(dead_band_pwm=0.2))
    world = world_of(drivers)
    run(drivers, Motion("forward", 0.2), 1.0)
    run(drivers, Motion("right", 0.15), 2.0)
    assert world.pose() == pytest.approx((2.5 * CELL, 5.5 * CELL, 0.0))
    assert drivers.encoders.ticks() == (0, 0)
    run(drivers, Motion("forward", 0.6), 3.0)  # (0.6 - 0.2) / 0.8 of 100 cm/s
    assert world.pose()[1] == pytest.approx(5.5 * CELL - 50.0)
    run(drivers, Motion("right", 0.3), 4.0)  # (0.3 - 0.2) / 0.8 of 180 deg/s
    assert world.pose()[2] == pytest.approx(22.5)


def test_acceleration_ramps_the_start_and_the_stop_rolls_on() -> None:
    """At 120 cm/s^2 a start to 60 cm/s takes 0.5 s (15 cm); a stop rolls 15 cm on, and the encoders count it."""
    drivers = make_drivers(make_mission(["......"] * 8, home=(7, 2)), robot=quiet(accel_cm_s2=120))
    world = world_of(drivers)
    start_y = world.pose()[1]
    run(drivers, Motion("forward", 0.6), 0.25)
    assert start_y - world.pose()[1] == pytest.approx(3.75)
    run(drivers, Motion("forward", 0.6), 1.0)
    assert start_y - world.pose()[1] == pytest.approx(45.0)
    run(drivers, STOP, 1.25)
    assert start_y - world.pose()[1] == pytest.approx(56.25)
    run(drivers, STOP, 3.0)
    assert start_y - world.pose()[1] == pytest.approx(60.0)
    assert drivers.encoders.ticks() == (58, 58)  # 60 cm / 20.4 cm x 20


def test_a_turn_coasts_past_the_moment_of_the_stop() -> None:
    """With acceleration a turn in place lags at the start and turns on after the stop by the same angle."""
    drivers = make_drivers(robot=quiet(accel_cm_s2=100))
    world = world_of(drivers)
    ramp_deg = 0.5 * 90.0 * (7.5 * math.pi / 2 / 100.0)  # 90 deg/s reached after rim speed / accel
    run(drivers, Motion("right", 0.5), 1.0)
    assert world.pose()[2] == pytest.approx(90.0 - ramp_deg)
    run(drivers, STOP, 2.0)
    assert world.pose()[2] == pytest.approx(90.0)
    assert world.pose()[:2] == pytest.approx((2.5 * CELL, 5.5 * CELL))


def reference_pose(
    commands: list[tuple[Motion, float]], accel: float, gains: tuple[float, float], dt: float = 1e-4
) -> tuple[float, float, float]:
    """Euler integration of the wheel speeds (each ramping toward its target at ``accel``) from the centre
    of (5, 2) facing forward: an independent check of the closed form."""
    x, y, th = 2.5 * CELL, 5.5 * CELL, 0.0
    wl = wr = 0.0
    t = 0.0
    rim = 7.5 * 180.0 * math.pi / 180.0
    for motion, until in commands:
        if motion.action == "forward":
            curve = getattr(motion, "curve", 0.0)
            tl = 100.0 * motion.pwm * min(1.0, 1.0 + curve)
            tr = 100.0 * motion.pwm * min(1.0, 1.0 - curve)
        elif motion.action in ("left", "right"):
            tl = rim * motion.pwm * (1 if motion.action == "right" else -1)
            tr = -tl
        else:
            tl = tr = 0.0
        while t < until - 1e-12:
            step = accel * dt
            wl += max(-step, min(step, tl - wl))
            wr += max(-step, min(step, tr - wr))
            vl, vr = gains[0] * wl, gains[1] * wr
            v, omega = 0.5 * (vl + vr), (vl - vr) / 15.0
            a = th + 0.5 * omega * dt
            x += v * dt * math.sin(a)
            y -= v * dt * math.cos(a)
            th += omega * dt
            t += dt
    return x, y, math.degrees(th) % 360.0


def test_ramps_and_direct_drive_turn_changes_match_a_fine_integration() -> None:
    """Start, drift, a direct drive-to-turn change, a turn reversal and a stop, against Euler at 0.1 ms."""
    mission = make_mission(["......"] * 8, home=(7, 2))
    commands = [
        (Motion("forward", 0.6), 1.0),
        (Motion("right", 0.5), 1.6),
        (Motion("left", 0.4), 2.3),
        (Motion("forward", 0.5), 3.0),
        (STOP, 4.0),
    ]
    drivers = build_sim_drivers(mission, Scenario(robot=quiet(accel_cm_s2=150, drift_cm_per_m=12)), seed=1)
    world = world_of(drivers)
    for motion, until in commands:
        run(drivers, motion, until)
    drive = world._drive  # noqa: SLF001 - the gains drawn for this seed
    x, y, th = reference_pose(commands, 150.0, (drive.gain_l, drive.gain_r))
    x1, y1, th1 = world.pose()
    assert (x1, y1 - 2 * CELL) == pytest.approx((x, y), abs=0.05)
    assert (th1 - th + 180.0) % 360.0 - 180.0 == pytest.approx(0.0, abs=0.05)


def test_a_turn_reversal_with_acceleration_stays_in_place() -> None:
    """Right then left with matched wheels only rotates: 180 tau - 2 ramp angles, and no translation."""
    drivers = make_drivers(robot=quiet(accel_cm_s2=100))
    world = world_of(drivers)
    run(drivers, Motion("right", 0.5), 1.0)
    run(drivers, Motion("left", 0.5), 2.0)
    run(drivers, STOP, 3.0)
    tau = 7.5 * math.pi / 2 / 100.0
    assert world.pose() == pytest.approx((2.5 * CELL, 5.5 * CELL, 180.0 * tau - 90.0 * tau))


def test_each_drive_draws_its_own_along_track_factor() -> None:
    """drive_spread 0.05 spreads 10 cm drives by about 0.5 cm (SD), while the encoders count the same each time."""
    mission = make_mission(["." * 40], home=(0, 0), facing="right")
    drivers = make_drivers(mission, robot=quiet(drive_spread=0.05))
    world = world_of(drivers)
    lengths, counts = [], []
    t = 0.0
    for _ in range(200):
        x0, ticks0 = world.pose()[0], drivers.encoders.ticks()[0]
        run(drivers, Motion("forward", 0.2), t + 0.5)  # 10 cm of wheel travel
        run(drivers, STOP, t + 0.6)
        t += 0.6
        lengths.append(world.pose()[0] - x0)
        counts.append(drivers.encoders.ticks()[0] - ticks0)
    assert statistics.fmean(lengths) == pytest.approx(10.0, abs=0.15)
    assert statistics.stdev(lengths) == pytest.approx(0.5, rel=0.15)
    assert max(counts) - min(counts) <= 1


def test_a_turn_in_place_creeps_sideways_to_a_side_drawn_per_turn() -> None:
    """turn_creep_cm 2 slides the centre 2 cm per 90 deg, across the heading the turn started from."""
    sides = set()
    for seed in range(8):
        drivers = make_drivers(seed=seed, robot=quiet(turn_creep_cm=2.0))
        world = world_of(drivers)
        run(drivers, Motion("right", 0.5), 1.0)  # 90 deg
        x, y, theta = world.pose()
        assert theta == pytest.approx(90.0)
        assert abs(x - 2.5 * CELL) == pytest.approx(2.0) and y == pytest.approx(5.5 * CELL)
        sides.add(x > 2.5 * CELL)
    assert sides == {True, False}


@dataclass(frozen=True)
class Steered:
    """A forward motion that steers (what Motion carries once it has a curve)."""

    action: str
    pwm: float
    curve: float


def test_a_curved_forward_slows_one_wheel_as_gpiozero_does() -> None:
    """curve 0.2 at PWM 0.5 drives the right wheel at 0.4: a right-hand arc; -0.2 the mirror image."""
    ends = []
    for curve in (0.2, -0.2):
        drivers = make_drivers(make_mission(["......"] * 8, home=(7, 2)), robot=quiet())
        run(drivers, Steered("forward", 0.5, curve), 1.0)  # type: ignore[arg-type]
        ends.append(world_of(drivers).pose())
    radius, phi = 45.0 / (10.0 / 15.0), 10.0 / 15.0  # v = 45 cm/s, omega = 10 / 15 rad/s
    x, y, theta = ends[0]
    assert (x - 2.5 * CELL, 7.5 * CELL - y) == pytest.approx((radius * (1 - math.cos(phi)), radius * math.sin(phi)))
    assert theta == pytest.approx(math.degrees(phi))
    assert ends[1][0] - 2.5 * CELL == pytest.approx(-(x - 2.5 * CELL)) and ends[1][2] == pytest.approx(360 - theta)


def test_steering_with_acceleration_matches_a_fine_integration() -> None:
    """Curves changing every half second while the wheels ramp, against Euler at 0.1 ms."""
    mission = make_mission(["......"] * 8, home=(7, 2))
    commands = [
        (Steered("forward", 0.6, 0.0), 0.5),
        (Steered("forward", 0.6, 0.3), 1.0),
        (Steered("forward", 0.6, -0.2), 1.5),
        (STOP, 2.5),
    ]
    drivers = build_sim_drivers(mission, Scenario(robot=quiet(accel_cm_s2=200)), seed=1)
    world = world_of(drivers)
    for motion, until in commands:
        run(drivers, motion, until)  # type: ignore[arg-type]
    x, y, th = reference_pose(commands, 200.0, (1.0, 1.0))  # type: ignore[arg-type]
    x1, y1, th1 = world.pose()
    assert (x1, y1 - 2 * CELL) == pytest.approx((x, y), abs=0.05)
    assert (th1 - th + 180.0) % 360.0 - 180.0 == pytest.approx(0.0, abs=0.05)
