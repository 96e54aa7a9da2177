"""The owner's set-up steps on the simulator: bearings, compass and drive calibration, and writing the
results back into mission files without losing a comment."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from btnav.drivers.base import DriverSet
from btnav.drivers.sim import SimWorld, build_sim_drivers
from btnav.errors import CalibrationError, DriverError
from btnav.formats.mission import Bearings, CompassWiring, DriversConfig, Mission, load_mission
from btnav.formats.mission_edit import write_mission_values
from btnav.formats.scenario import Fault, Scenario, SimRobotConfig
from btnav.motion import STOP
from btnav.planning.grid import Grid
from btnav.tools.calibrate import (
    calibrate_compass,
    calibrate_drive,
    circular_mean_deg,
    hand_turner,
    measure_bearings,
    report_bearings,
)
from tests.helpers import InterruptingClock
from tests.test_mission_edit import BLOCK_MISSION, comment_lines, copy_paper

CELL = 60.96
UNEVEN = Bearings(forward=350.0, right=75.0, backward=170.0, left=262.0)
THETA = {"forward": 0.0, "right": 90.0, "backward": 180.0, "left": 270.0}


def open_mission(
    bearings: Bearings = UNEVEN, rows: int = 8, cols: int = 7, drivers: DriversConfig | None = None
) -> Mission:
    return Mission(
        name="t",
        grid=Grid.from_rows(["." * cols] * rows),
        cell_size_cm=CELL,
        keypoints={"home": (rows - 1, cols // 2)},
        start="home",
        start_facing="forward",
        bearings=bearings,
        drivers=drivers or DriversConfig(),
    )


def sim(mission: Mission | None = None, seed: int = 0, **robot: object) -> DriverSet:
    return build_sim_drivers(mission or open_mission(), Scenario(robot=SimRobotConfig(**robot)), seed=seed)  # type: ignore[arg-type]


def world_of(drivers: DriverSet) -> SimWorld:
    return drivers.world  # type: ignore[no-any-return]


def angle_error(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


# --- bearings -----------------------------------------------------------------------------------


def test_circular_mean_averages_across_north() -> None:
    """350° and 10° average to 0°, with a spread of about 10°."""
    mean, spread = circular_mean_deg([350.0, 10.0])
    assert angle_error(mean, 0.0) < 1e-9
    assert 9.0 < spread < 11.0


def test_measured_bearings_match_uneven_mission_bearings() -> None:
    """Facing each map direction on the simulator gives the mission's bearings back within 1°, even when
    they are not 90° apart and forward is just west of north."""
    drivers = sim()
    measured = measure_bearings(drivers, hand_turner(drivers))
    assert list(measured) == ["forward", "right", "backward", "left"]
    for direction, value in measured.items():
        assert 0.0 <= value < 360.0
        assert angle_error(value, UNEVEN.of(direction)) <= 1.0


def test_measure_bearings_asks_once_per_direction_in_clockwise_order() -> None:
    """ask() is called four times, forward first, then right, backward and left, each naming the direction."""
    drivers = sim()
    messages: list[str] = []
    turn = hand_turner(drivers)

    def ask(message: str) -> None:
        messages.append(message)
        turn(message)

    measure_bearings(drivers, ask, samples=5)
    assert len(messages) == 4
    assert [f"map-{d}" in m for d, m in zip(["forward", "right", "backward", "left"], messages)] == [True] * 4


def test_bearings_measured_counter_clockwise_fail_clearly() -> None:
    """Turning the robot left between directions gives bearings out of clockwise order: a clear error."""
    drivers = sim(compass_noise_deg=0.0)
    order = iter([0.0, 270.0, 180.0, 90.0])
    with pytest.raises(CalibrationError, match="clockwise"):
        measure_bearings(drivers, lambda _: world_of(drivers).turn_by_hand(next(order)), samples=4)


def test_an_unreadable_compass_fails_with_one_clear_error() -> None:
    """When fewer than half the readings are readable the error names the direction and the count."""
    drivers = build_sim_drivers(open_mission(), Scenario(faults=(Fault("compass", "none"),)))
    with pytest.raises(DriverError, match=r"facing forward: only 0 of 20 readings"):
        measure_bearings(drivers, hand_turner(drivers))


def test_some_failed_readings_are_skipped() -> None:
    """Readings that raise a DriverError for part of the time are skipped and the bearing still comes out."""
    drivers = build_sim_drivers(open_mission(), Scenario(faults=(Fault("compass", "error", 0.0, 0.3),)))
    measured = measure_bearings(drivers, hand_turner(drivers), samples=20, hz=20.0)
    assert angle_error(measured["forward"], UNEVEN.forward) <= 1.0


def test_readings_that_spread_widely_are_refused() -> None:
    """A compass whose readings scatter tens of degrees gives an error instead of a bearing."""
    drivers = sim(compass_noise_deg=40.0)
    with pytest.raises(CalibrationError, match="spread"):
        measure_bearings(drivers, hand_turner(drivers))


def test_measured_bearings_are_written_back_keeping_comments(tmp_path: Path) -> None:
    """Bearings measured with a 3° compass bias are written into a block mapping with comments; the file
    loads with the new values and every comment and other line is as it was."""
    path = tmp_path / "mission.yaml"
    path.write_text(BLOCK_MISSION)
    mission = load_mission(path)
    drivers = build_sim_drivers(mission, Scenario(robot=SimRobotConfig(compass_bias_deg=3.0)))
    measured = measure_bearings(drivers, hand_turner(drivers))
    write_mission_values(path, "bearings", measured)
    text = path.read_text()
    reloaded = load_mission(path)
    for direction, value in measured.items():
        assert reloaded.bearings.of(direction) == value
        assert angle_error(value, mission.bearings.of(direction) + 3.0) <= 1.0
    assert comment_lines(text) == [
        line.replace("10.0", f"{measured['forward']!r}").replace("190.0", f"{measured['backward']!r}")
        for line in comment_lines(BLOCK_MISSION)
    ]
    before, after = BLOCK_MISSION.splitlines(), text.splitlines()
    assert len(before) == len(after)
    changed = [i for i, (a, b) in enumerate(zip(before, after)) if a != b]
    assert [before[i].split(":")[0] for i in changed] == ["  forward", "  right", "  backward", "  left"]


# --- writing mission values ---------------------------------------------------------------------


# --- compass ------------------------------------------------------------------------------------


DISTORTED = {"compass_hard_iron": (120.0, -80.0), "compass_soft_iron": (1.0, 0.8), "compass_noise_deg": 0.0}


def worst_heading_error(drivers: DriverSet) -> float:
    """Turn the simulated robot by hand through a full circle; the largest compass error against the truth."""
    world = world_of(drivers)
    worst = 0.0
    for tenth in range(0, 3600, 5):
        world.turn_by_hand(tenth / 10.0)
        worst = max(worst, angle_error(drivers.compass.heading_deg(), world.true_heading_bearing()))  # type: ignore[arg-type]
    return worst


def test_compass_calibration_recovers_hard_and_soft_iron() -> None:
    """On a sim with hard iron (120, -80) and a 1.25 axis ratio the spin finds the offsets and the ratio,
    the corrected field is a circle, and the heading error before was HARDWARE.md's 37.7°."""
    drivers = sim(**DISTORTED)
    result = calibrate_compass(drivers)
    assert result.offsets[0] == pytest.approx(120.0, abs=1.0)
    assert result.offsets[1] == pytest.approx(-80.0, abs=1.0)
    assert result.scales[1] / result.scales[0] == pytest.approx(1.25, abs=0.01)
    assert result.residual_deg < 0.3
    assert result.before_deg == pytest.approx(37.7, abs=0.5)
    assert result.turned_deg >= 360.0
    assert result.duration_s >= 20.0
    assert result.samples >= 20 * 20
    assert world_of(drivers).motion == STOP


def test_the_calibration_makes_the_heading_right() -> None:
    """Uncalibrated the simulated compass is up to ~38° off; with the calibration in the mission it is
    within half a degree all the way round."""
    mission = open_mission()
    assert worst_heading_error(sim(mission, **DISTORTED)) > 35.0
    result = calibrate_compass(sim(mission, **DISTORTED))
    wiring = DriversConfig(compass=CompassWiring(offsets=result.offsets, scales=result.scales))
    calibrated = dataclasses.replace(mission, drivers=wiring)
    assert worst_heading_error(sim(calibrated, **DISTORTED)) < 0.5


def test_compass_calibration_is_written_into_the_mission(tmp_path: Path) -> None:
    """The calibration's mission_values() go into drivers.compass and load back unchanged."""
    path = copy_paper(tmp_path)
    result = calibrate_compass(build_sim_drivers(load_mission(path), Scenario(robot=SimRobotConfig(**DISTORTED))))  # type: ignore[arg-type]
    write_mission_values(path, "drivers.compass", result.mission_values())
    compass = load_mission(path).drivers.compass
    assert (compass.offsets, compass.scales) == (result.offsets, result.scales)


def test_the_spin_lasts_at_least_one_full_turn() -> None:
    """With a slow turn the spin goes on past duration_s until the compass has turned a full circle."""
    drivers = sim(turn_rate_deg_s=40.0, **DISTORTED)  # 12°/s at PWM 0.3: a turn takes 30 s
    result = calibrate_compass(drivers, duration_s=5.0)
    assert result.turned_deg >= 360.0
    assert result.duration_s > 5.0
    assert result.offsets[0] == pytest.approx(120.0, abs=1.0)


def test_a_spin_that_never_turns_fails_and_stops_the_motors() -> None:
    """A robot that hardly turns runs into the time limit: a clear error and the motors stopped."""
    drivers = sim(turn_rate_deg_s=1.0)
    with pytest.raises(CalibrationError, match=r"turned only \d+° of the 360°"):
        calibrate_compass(drivers, duration_s=2.0, max_s=10.0)
    assert world_of(drivers).motion == STOP


def test_ctrl_c_during_the_spin_stops_the_motors() -> None:
    """An interrupt in the middle of the spin leaves the motors stopped."""
    drivers = sim()
    drivers.clock = InterruptingClock(drivers.clock, 50)
    with pytest.raises(KeyboardInterrupt):
        calibrate_compass(drivers)
    assert world_of(drivers).motion == STOP


def test_a_compass_without_raw_readings_is_refused() -> None:
    """A compass driver with no read_raw() gives one clear error and the motors never move."""

    class HeadingOnly:
        def heading_deg(self) -> float:
            return 0.0

    drivers = sim()
    drivers.compass = HeadingOnly()
    with pytest.raises(CalibrationError, match="HeadingOnly has no read_raw"):
        calibrate_compass(drivers)
    assert world_of(drivers).now_s() == 0.0


# --- drive --------------------------------------------------------------------------------------


def test_drive_calibration_matches_the_missions_ticks_per_cell() -> None:
    """A straight run on the simulator counts the mission's ticks per cell (within 1 %) with no drift."""
    mission = open_mission()
    drivers = sim(mission)
    result = calibrate_drive(drivers, mission, seconds=2.0)
    assert result.distance_source == "simulator"
    assert result.distance_cm == pytest.approx(120.0, abs=0.5)  # 2 s at 60 cm/s
    assert result.ticks_per_cell == pytest.approx(mission.ticks_per_cell, rel=0.01)
    assert result.configured_ticks_per_cell == mission.ticks_per_cell
    assert result.wheel_circumference_cm == pytest.approx(mission.robot.wheel_circumference_cm, rel=0.01)
    assert result.drift_deg is not None and abs(result.drift_deg) < 1.0  # compass noise 0.5°
    assert result.stop_reason == "time"
    assert world_of(drivers).motion == STOP


def test_drive_calibration_sees_the_drift() -> None:
    """With 10 cm/m of drift the heading turns by many degrees and the wheels count differently."""
    mission = open_mission()
    result = calibrate_drive(sim(mission, drift_cm_per_m=10.0), mission, seconds=2.0)
    assert result.drift_deg is not None and abs(result.drift_deg) > 10.0
    assert result.ticks_left != result.ticks_right


def test_drive_calibration_sees_wheel_slip() -> None:
    """20 % slip: the wheels count 1 / 0.8 of the mission's ticks per cell of real distance."""
    mission = open_mission()
    result = calibrate_drive(sim(mission, encoder_slip=0.2), mission, seconds=2.0)
    assert result.ticks_per_cell == pytest.approx(mission.ticks_per_cell / 0.8, rel=0.01)


def test_a_measured_distance_wins_over_the_simulator() -> None:
    """When the owner measured the distance, that is the distance used."""
    mission = open_mission()
    result = calibrate_drive(sim(mission), mission, seconds=2.0, measured_cm=100.0)
    assert result.distance_source == "measured"
    assert result.ticks_per_cell == pytest.approx((result.ticks_left + result.ticks_right) / 2 / 100.0 * CELL)


def test_on_a_robot_the_distance_is_asked_for() -> None:
    """Without the simulator's truth, measure() is asked after the run; without it, a clear error."""
    mission = open_mission()
    robot = dataclasses.replace(sim(mission), world=None)
    with pytest.raises(CalibrationError, match="measure it with a tape"):
        calibrate_drive(robot, mission)
    prompts: list[str] = []
    result = calibrate_drive(robot, mission, seconds=2.0, measure=lambda p: prompts.append(p) or 110.0)
    assert len(prompts) == 1 and "cm" in prompts[0]
    assert result.distance_source == "asked"
    assert result.distance_cm == 110.0


def test_the_run_stops_before_an_obstacle() -> None:
    """A wall close ahead ends the run early, stopped, and says so."""
    mission = open_mission(rows=3)
    drivers = sim(mission)
    result = calibrate_drive(drivers, mission, seconds=5.0)
    assert result.stop_reason.startswith("obstacle")
    assert result.driven_s < 5.0
    assert world_of(drivers).collisions == 0
    assert world_of(drivers).motion == STOP


def test_ctrl_c_during_the_run_stops_the_motors() -> None:
    """An interrupt in the middle of the run leaves the motors stopped."""
    mission = open_mission()
    drivers = sim(mission)
    drivers.clock = InterruptingClock(drivers.clock, 15)
    with pytest.raises(KeyboardInterrupt):
        calibrate_drive(drivers, mission)
    assert world_of(drivers).motion == STOP
    assert math.isfinite(world_of(drivers).now_s())


def test_reports_say_what_was_found() -> None:
    """The printed reports name the offsets, the before/after error, ticks per cell and the change per bearing."""
    compass = calibrate_compass(sim(**DISTORTED))
    assert compass.report()[0].startswith("offsets [120, -80]  scales [0.9, 1.125]")
    assert "up to 37.8°" in compass.report()[1]
    mission = open_mission()
    drive = calibrate_drive(sim(mission), mission, seconds=2.0)
    assert "(the mission says 59.8, " in drive.report()[1]
    assert report_bearings({"forward": 352.0}, {"forward": 350.0}) == ["forward  352.0°  (mission 350°, +2.0°)"]
