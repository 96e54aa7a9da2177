"""Scenario files: what loads, and the one clear error (line and field) for each way a file can be wrong."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from btnav.errors import MissionError
from btnav.formats.mission import Mission, load_mission
from btnav.formats.scenario import Fault, Kidnap, Obstacle, Scenario, SimRobotConfig, load_scenario
from tests.helpers import MISSIONS

# A 4 x 5 map with walls at (1, 1) and (3, 3).
MISSION = """\
name: scenario-tests
map:
  grid: |
    .....
    .#...
    .....
    ...#.
keypoints:
  home: [0, 0]
  a: [3, 4]
start: home
bearings: {forward: 0, right: 90, backward: 180, left: 270}
"""


@pytest.fixture
def mission(write_mission) -> Mission:
    return load_mission(write_mission(MISSION))


@pytest.fixture
def scenario_error(tmp_path: Path, mission: Mission):
    """Load scenario text against the 4 x 5 mission and return the MissionError it must raise."""

    def load(text: str) -> MissionError:
        path = tmp_path / "scenario.yaml"
        path.write_text(text)
        with pytest.raises(MissionError) as info:
            load_scenario(path, mission)
        exc = info.value
        assert exc.file == str(path)
        assert len(str(exc).splitlines()) == 1
        return exc

    return load


def where(exc: MissionError) -> tuple[int | None, str | None]:
    return exc.line, exc.field


def test_full_scenario_loads(tmp_path: Path, mission: Mission):
    """Every section loads into its dataclass, defaults filled in where a value is left out."""
    path = tmp_path / "scenario.yaml"
    path.write_text(
        "world:\n  grid: |\n    .....\n    .#...\n    ..#..\n    ...#.\n"
        "robot: {compass_noise_deg: 1.5, range_dropout: 0.1}\n"
        "obstacles:\n"
        "  - {cell: [0, 2], from_s: 1, to_s: 4}\n"
        "  - {walk: [[2, 0], [2, 1], [3, 1]], from_s: 2, step_s: 1.5}\n"
        "faults:\n  - {sensor: compass, kind: stuck, from_s: 3}\n"
    )
    s = load_scenario(path, mission)
    assert s.world is not None and bool(s.world.blocked[2, 2]) and not mission.grid.blocked[2, 2]
    assert s.robot == SimRobotConfig(compass_noise_deg=1.5, range_dropout=0.1)
    assert s.obstacles == (
        Obstacle(walk=((0, 2),), from_s=1.0, to_s=4.0),
        Obstacle(walk=((2, 0), (2, 1), (3, 1)), from_s=2.0, step_s=1.5),
    )
    assert s.faults == (Fault(sensor="compass", kind="stuck", from_s=3.0, to_s=None),)
    assert s.path == str(path)


def test_empty_file_is_the_default_world(tmp_path: Path, mission: Mission):
    """A scenario file with nothing (or only comments) in it is the mission's own world."""
    path = tmp_path / "s.yaml"
    path.write_text("# nothing happens today\n")
    assert load_scenario(path, mission).obstacles == ()


def test_empty_mapping_is_the_default_world(tmp_path: Path, mission: Mission):
    """A scenario of ``{}`` is the mission's own map with the default robot, no obstacles and no faults."""
    path = tmp_path / "scenario.yaml"
    path.write_text("{}\n")
    s = load_scenario(path, mission)
    assert s.world is None and s.robot == Scenario().robot and s.obstacles == () and s.faults == ()


def test_obstacle_cells_are_checked_against_the_world(tmp_path: Path, mission: Mission):
    """A cell that is a wall on the mission map but free in the scenario's world may hold an obstacle."""
    path = tmp_path / "scenario.yaml"
    path.write_text("world:\n  grid: |\n" + "    .....\n" * 4 + "obstacles:\n  - {cell: [1, 1]}\n")
    assert load_scenario(path, mission).obstacles[0].walk == ((1, 1),)


# --- unknown keys, with a did-you-mean -----------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "line", "field", "suggestion"),
    [
        ("obstacle:\n  - {cell: [0, 1]}\n", 1, "obstacle", "obstacles"),
        ("robot: {compas_noise_deg: 1}\n", 1, "robot.compas_noise_deg", "compass_noise_deg"),
        ("obstacles:\n  - {cell: [0, 1], form_s: 3}\n", 2, "obstacles[0].form_s", "from_s"),
        ("faults:\n  - {sensor: compass, kind: error, frm_s: 1}\n", 2, "faults[0].frm_s", "from_s"),
        ("world:\n  grdi: |\n    .....\n", 2, "world.grdi", "grid"),
    ],
    ids=["top", "robot", "obstacle", "fault", "world"],
)
def test_unknown_key_suggests_the_near_one(scenario_error, text, line, field, suggestion):
    """An unknown key names its line and field and suggests the key that was probably meant."""
    exc = scenario_error(text)
    assert where(exc) == (line, field)
    assert f"did you mean {suggestion!r}" in exc.message


# --- the world -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    ["world:\n  grid: |\n    ...\n    ...\n", "world: {grid: ['.....', '.....']}\n"],
    ids=["block", "list"],
)
def test_world_of_another_size(scenario_error, text):
    """A world that is not the mission map's size says both sizes, at the world."""
    exc = scenario_error(text)
    assert exc.field == "world" and exc.line in (1, 2)
    assert "4 x 5" in exc.message and "same size" in exc.message


def test_world_map_file_that_is_missing(scenario_error):
    """A world read from a map file that does not exist names the file, at its line."""
    exc = scenario_error("robot: {}\nworld:\n  file: nothere.txt\n")
    assert where(exc) == (3, "world.file")
    assert "nothere.txt" in exc.message


# --- obstacles -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    ["obstacles:\n  - {cell: [0, 1], walk: [[0, 1]]}\n", "obstacles:\n  - {from_s: 1}\n"],
    ids=["both", "neither"],
)
def test_obstacle_needs_exactly_one_of_cell_and_walk(scenario_error, text):
    """An obstacle with both or neither of cell and walk is refused at its entry."""
    exc = scenario_error(text)
    assert where(exc) == (2, "obstacles[0]")
    assert "exactly one of" in exc.message


@pytest.mark.parametrize(
    ("walk", "field"),
    [("[[0, 0], [0, 1], [0, 3]]", "obstacles[0].walk[2]"), ("[[2, 0], [3, 1]]", "obstacles[0].walk[1]")],
    ids=["jump", "diagonal"],
)
def test_walk_with_a_step_that_is_not_a_neighbour(scenario_error, walk, field):
    """A walker moves to a 4-neighbour each step; the first step that does not is named."""
    exc = scenario_error(f"obstacles:\n  - walk: {walk}\n    step_s: 1\n")
    assert where(exc) == (2, field)
    assert "not one step" in exc.message


def test_walk_without_step_s(scenario_error):
    """A walk of several cells needs step_s, and the error says so at the obstacle."""
    exc = scenario_error("obstacles:\n  - {cell: [0, 1], to_s: 3}\n  - {walk: [[0, 0], [0, 1]]}\n")
    assert where(exc) == (3, "obstacles[1].step_s")
    assert "step_s" in exc.message


@pytest.mark.parametrize(
    ("obstacle", "field", "words"),
    [
        ("{walk: [[0, 1], [1, 1]], step_s: 1}", "obstacles[0].walk[1]", "is a wall"),
        ("{cell: [3, 3]}", "obstacles[0].cell", "is a wall"),
        ("{walk: [[0, 4], [0, 5]], step_s: 1}", "obstacles[0].walk[1]", "outside the 4 x 5 map"),
        ("{cell: [-1, 0]}", "obstacles[0].cell", "outside the 4 x 5 map"),
        ("{cell: [4, 0]}", "obstacles[0].cell", "outside the 4 x 5 map"),
    ],
    ids=["walk-on-wall", "cell-on-wall", "walk-off-map", "negative-row", "row-past-end"],
)
def test_obstacle_cell_on_a_wall_or_off_the_map(scenario_error, obstacle, field, words):
    """A moving obstacle stands on free cells of the map; the offending cell is named."""
    exc = scenario_error(f"obstacles:\n  - {obstacle}\n")
    assert where(exc) == (2, field)
    assert words in exc.message


@pytest.mark.parametrize(
    ("cell", "words"), [("[true, 1]", "whole number"), ("[0.0, 1]", "whole number"), ("[0]", "2 values")]
)
def test_obstacle_cell_is_two_whole_numbers(scenario_error, cell, words):
    """A cell is [row, col] of two whole numbers: booleans, floats and short lists are refused."""
    exc = scenario_error(f"obstacles:\n  - {{cell: {cell}}}\n")
    assert exc.line == 2 and exc.field is not None and exc.field.startswith("obstacles[0].cell")
    assert words in exc.message


def test_empty_walk(scenario_error):
    """A walk with no cells is refused."""
    exc = scenario_error("obstacles:\n  - {walk: [], step_s: 1}\n")
    assert where(exc) == (2, "obstacles[0].walk")


def test_obstacles_must_be_a_list(scenario_error):
    """``obstacles`` is a list of entries, not one mapping."""
    exc = scenario_error("obstacles: {cell: [0, 1]}\n")
    assert where(exc) == (1, "obstacles")
    assert "expected a list" in exc.message


# --- times ---------------------------------------------------------------------------------------


def test_obstacle_to_s_before_from_s(scenario_error):
    """An obstacle that would leave before it appears is refused at its to_s."""
    exc = scenario_error("obstacles:\n  - {cell: [0, 1], from_s: 5, to_s: 2}\n")
    assert where(exc) == (2, "obstacles[0].to_s")
    assert "before from_s" in exc.message


def test_fault_to_s_before_from_s(scenario_error):
    """A fault window that ends before it starts is refused on its line."""
    exc = scenario_error("robot: {}\nfaults:\n  - {sensor: range, kind: none, from_s: 5, to_s: 2}\n")
    assert exc.line == 3 and exc.field is not None and exc.field.startswith("faults[0]")
    assert "before from_s" in exc.message


def test_fault_to_s_before_from_s_names_to_s(scenario_error):
    """Like an obstacle's, a fault's bad window names the to_s field."""
    exc = scenario_error("faults:\n  - {sensor: range, kind: none, from_s: 5, to_s: 2}\n")
    assert exc.field == "faults[0].to_s"


@pytest.mark.parametrize(
    ("text", "field", "bound"),
    [
        ("obstacles:\n  - {cell: [0, 1], from_s: -1}\n", "obstacles[0].from_s", ">= 0"),
        ("obstacles:\n  - {cell: [0, 1], to_s: -1}\n", "obstacles[0].to_s", ">= 0"),
        ("obstacles:\n  - {walk: [[0, 0], [0, 1]], step_s: 0}\n", "obstacles[0].step_s", "> 0"),
        ("obstacles:\n  - {walk: [[0, 0], [0, 1]], step_s: -2}\n", "obstacles[0].step_s", "> 0"),
        ("faults:\n  - {sensor: range, kind: none, from_s: -1}\n", "faults[0].from_s", ">= 0"),
        ("faults:\n  - {sensor: range, kind: none, to_s: -0.5}\n", "faults[0].to_s", ">= 0"),
    ],
    ids=["from_s", "to_s", "step_s-zero", "step_s-negative", "fault-from_s", "fault-to_s"],
)
def test_negative_times(scenario_error, text, field, bound):
    """Times are never negative, step_s is positive; the error states the allowed range."""
    exc = scenario_error(text)
    assert where(exc) == (2, field)
    assert "out of range" in exc.message and bound in exc.message


@pytest.mark.parametrize("value", [".nan", ".inf"])
def test_times_are_finite(scenario_error, value):
    """NaN and infinity are refused as times."""
    exc = scenario_error(f"faults:\n  - {{sensor: range, kind: none, from_s: {value}}}\n")
    assert where(exc) == (2, "faults[0].from_s")
    assert "finite" in exc.message


# --- faults and the robot ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("fault", "field", "words"),
    [
        ("{sensor: sonar, kind: error}", "faults[0].sensor", "'sonar' is not one of compass, range, encoders"),
        ("{sensor: compas, kind: error}", "faults[0].sensor", "did you mean 'compass'"),
        ("{sensor: range, kind: broken}", "faults[0].kind", "'broken' is not one of error, none, stuck"),
        ("{sensor: range, kind: 3}", "faults[0].kind", "the number 3 is not one of"),
        ("{sensor: range}", "faults[0].kind", "missing required field 'kind'"),
    ],
    ids=["sensor", "sensor-typo", "kind", "kind-number", "kind-missing"],
)
def test_fault_with_an_unknown_sensor_or_kind(scenario_error, fault, field, words):
    """A fault names one of the simulated sensors and one of the fault kinds."""
    exc = scenario_error(f"faults:\n  - {fault}\n")
    assert where(exc) == (2, field)
    assert words in exc.message


@pytest.mark.parametrize(
    ("robot", "field"),
    [
        ("{range_dropout: 1.5}", "robot.range_dropout"),
        ("{encoder_slip: 1}", "robot.encoder_slip"),
        ("{compass_noise_deg: -0.1}", "robot.compass_noise_deg"),
        ("{speed_cm_s: 0}", "robot.speed_cm_s"),
    ],
)
def test_robot_values_out_of_range(scenario_error, robot, field):
    """The simulated robot's numbers are range-checked like a mission's."""
    exc = scenario_error(f"robot: {robot}\n")
    assert where(exc) == (1, field)
    assert "out of range" in exc.message


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("obstacles: [\n", 2, "YAML syntax"),
        ("robot: {}\nrobot: {}\n", 2, "duplicate key 'robot'"),
        ("robot: !!python/object/apply:os.system ['true']\n", 1, "is not allowed"),
        ("- a list\n", 1, "a scenario is a mapping"),
    ],
    ids=["syntax", "duplicate", "python-tag", "not-a-mapping"],
)
def test_file_level_mistakes(scenario_error, text, line, words):
    """Syntax errors, duplicate keys, tags and a non-mapping file are one-line errors with a line."""
    exc = scenario_error(text)
    assert exc.line == line
    assert words in exc.message


# --- the shipped scenarios -----------------------------------------------------------------------


@pytest.mark.parametrize("path", sorted((MISSIONS / "scenarios").glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_scenarios_load_against_the_mall(path: Path):
    """Every shipped scenario is valid for missions/mall.yaml, and every obstacle stands on a free cell."""
    mall = load_mission(MISSIONS / "mall.yaml")
    scenario = load_scenario(path, mall)
    truth = scenario.world or mall.grid
    for obstacle in scenario.obstacles:
        assert all(truth.is_free(cell) for cell in obstacle.walk)


def test_mall_crowd_has_walkers_and_standers():
    """The crowd scenario holds both kinds of moving obstacle and a noisy robot."""
    mall = load_mission(MISSIONS / "mall.yaml")
    scenario = load_scenario(MISSIONS / "scenarios" / "mall-crowd.yaml", mall)
    assert any(len(o.walk) > 1 and o.step_s for o in scenario.obstacles)
    assert any(len(o.walk) == 1 for o in scenario.obstacles)
    assert scenario.robot.range_dropout > 0


def test_a_world_with_a_wall_on_the_start_cell_is_refused(scenario_error):
    """The robot starts on the mission's start cell; a world with a wall there is refused at the world."""
    exc = scenario_error("world:\n  grid: |\n    #....\n    .....\n    .....\n    .....\n")
    assert exc.line == 2 and exc.field == "world" and "start cell" in exc.message


# --- the real robot's imperfections, kidnaps and the shipped profiles -----------------------------

NEW_ROBOT_KEYS = {
    "dead_band_pwm": 0.2,
    "accel_cm_s2": 900.0,
    "drive_spread": 0.023,
    "turn_creep_cm": 1.0,
    "compass_rate_hz": 15.0,
    "compass_motor_deg": 2.0,
    "compass_field_sd_deg": 3.0,
    "compass_field_cells": 2.0,
    "range_far_noise_cm_per_m": 5.0,
    "range_ping_s": 0.06,
    "range_median_of": 3,
    "range_min_cm": 2.0,
    "range_grazing_deg": 45.0,
    "person_echo_p": 0.8,
    "encoder_miss_rate": 0.002,
    "encoder_bounce_rate": 0.005,
}


def test_every_new_robot_key_loads(tmp_path: Path, mission: Mission):
    """Each imperfection of a real robot is a robot key that loads into SimRobotConfig."""
    path = tmp_path / "scenario.yaml"
    path.write_text("robot:\n" + "".join(f"  {k}: {v}\n" for k, v in NEW_ROBOT_KEYS.items()))
    assert load_scenario(path, mission).robot == SimRobotConfig(**NEW_ROBOT_KEYS)  # type: ignore[arg-type]


def test_every_robot_key_has_a_doc_and_the_defaults_are_the_ideal_robot():
    """Each field says what it is (units, source), and ideal.yaml writes out exactly the defaults."""
    for f in dataclasses.fields(SimRobotConfig):
        assert len(f.metadata["doc"]) > 20, f.name
    ideal = load_scenario(MISSIONS / "scenarios" / "ideal.yaml", load_mission(MISSIONS / "mall.yaml"))
    assert ideal.robot == SimRobotConfig()
    written = {line.split(":")[0].strip() for line in (MISSIONS / "scenarios" / "ideal.yaml").open() if ": " in line}
    assert {f.name for f in dataclasses.fields(SimRobotConfig)} <= written


def test_every_paper_robot_number_names_its_source():
    """Each robot value in paper-robot.yaml has a comment beside it saying where it comes from."""
    lines = [line for line in (MISSIONS / "scenarios" / "paper-robot.yaml").open() if line.startswith("  ")]
    values = [line for line in lines if ":" in line.split("#")[0]]
    assert len(values) >= len(NEW_ROBOT_KEYS)
    assert all("#" in line and len(line.split("#", 1)[1].strip()) > 5 for line in values)


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("compass_noise_deg", 60),
        ("dead_band_pwm", 1.0),
        ("accel_cm_s2", -1),
        ("drive_spread", 0.5),
        ("drift_cm_per_m", 51),
        ("turn_creep_cm", 25),
        ("compass_rate_hz", 500),
        ("compass_motor_deg", 90),
        ("compass_field_sd_deg", 60),
        ("compass_field_cells", 0.1),
        ("range_far_noise_cm_per_m", 200),
        ("range_ping_s", 2),
        ("range_median_of", 10),
        ("range_min_cm", 60),
        ("range_grazing_deg", 90),
        ("person_echo_p", 1.5),
        ("encoder_miss_rate", 0.6),
        ("encoder_bounce_rate", -0.1),
        ("speed_cm_s", 5000),
        ("turn_rate_deg_s", 10000),
    ],
)
def test_robot_keys_have_sane_limits(scenario_error, key, value):
    """An absurd value (60 deg of compass noise, a dead band of 1) is one line at its line, column and field."""
    exc = scenario_error(f"robot:\n  compass_bias_deg: 0\n  {key}: {value}\n")
    assert (exc.line, exc.column, exc.field) == (3, len(key) + 5, f"robot.{key}")
    assert "out of range" in exc.message


def test_a_ping_period_too_short_for_an_hc_sr04_is_refused(scenario_error):
    """range_ping_s is 0 (a ping at every read) or at least 0.01 s."""
    exc = scenario_error("robot: {range_ping_s: 0.001}\n")
    assert where(exc) == (1, "robot.range_ping_s")
    assert "too short" in exc.message and "0.06" in exc.message


def test_the_median_is_of_a_whole_number_of_pings(scenario_error):
    """range_median_of is a whole number."""
    exc = scenario_error("robot: {range_median_of: 2.5}\n")
    assert where(exc) == (1, "robot.range_median_of") and "whole number" in exc.message


def test_a_dead_sensor_loads_and_has_no_end(tmp_path: Path, mission: Mission, scenario_error):
    """kind: dead loads for each sensor; with a to_s it is refused, pointing at none for a window."""
    path = tmp_path / "dead.yaml"
    path.write_text("faults:\n  - {sensor: range, kind: dead, from_s: 4}\n")
    assert load_scenario(path, mission).faults == (Fault(sensor="range", kind="dead", from_s=4.0),)
    exc = scenario_error("faults:\n  - {sensor: range, kind: dead, from_s: 1, to_s: 2}\n")
    assert where(exc) == (2, "faults[0].to_s") and "kind: none" in exc.message


def test_a_kidnap_loads_from_the_faults(tmp_path: Path, mission: Mission):
    """{kind: kidnap, at_s, cell} in the faults list is a Kidnap, kept apart from the sensor faults."""
    path = tmp_path / "kidnap.yaml"
    path.write_text(
        "faults:\n  - {sensor: compass, kind: none, from_s: 1, to_s: 2}\n  - {kind: kidnap, at_s: 30, cell: [2, 3]}\n"
    )
    s = load_scenario(path, mission)
    assert s.kidnaps == (Kidnap(kind="kidnap", at_s=30.0, cell=(2, 3)),)
    assert s.faults == (Fault(sensor="compass", kind="none", from_s=1.0, to_s=2.0),)


@pytest.mark.parametrize(
    ("fault", "field", "words"),
    [
        ("{kind: kidnap, at_s: 3, cell: [9, 0]}", "faults[0].cell", "outside the 4 x 5 map"),
        ("{kind: kidnap, at_s: 3, cell: [1, 1]}", "faults[0].cell", "is a wall"),
        ("{kind: kidnap, at_s: 3}", "faults[0].cell", "missing required field 'cell'"),
        ("{kind: kidnap, cell: [0, 1]}", "faults[0].at_s", "missing required field 'at_s'"),
        ("{kind: kidnap, at_s: -1, cell: [0, 1]}", "faults[0].at_s", "out of range"),
        ("{kind: kidnap, sensor: range, at_s: 3, cell: [0, 1]}", "faults[0].sensor", "unknown key 'sensor'"),
        ("{sensor: range, kind: dying}", "faults[0].kind", "not one of error, none, stuck, dead, kidnap"),
    ],
    ids=["off-map", "wall", "no-cell", "no-time", "negative-time", "sensor", "kinds"],
)
def test_a_kidnap_that_cannot_happen_is_one_line(scenario_error, fault, field, words):
    """A kidnap needs a time and a free cell on the map; each mistake names its field."""
    exc = scenario_error(f"faults:\n  - {fault}\n")
    assert where(exc) == (2, field)
    assert words in exc.message


def test_a_world_file_outside_the_scenarios_folder_is_refused(tmp_path: Path, mission: Mission, monkeypatch):
    """``world.file`` is kept inside the scenario's folder, like a mission's ``map.file``."""
    monkeypatch.delenv("BTNAV_MAP_ANYWHERE", raising=False)
    (tmp_path / "w.txt").write_text(".....\n.#...\n.....\n...#.\n")
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "scenario.yaml").write_text("world: {file: ../w.txt}\n")
    with pytest.raises(MissionError, match="outside the scenario's folder") as info:
        load_scenario(tmp_path / "s" / "scenario.yaml", mission)
    assert info.value.field == "world.file" and info.value.line == 1
    monkeypatch.setenv("BTNAV_MAP_ANYWHERE", "1")
    assert load_scenario(tmp_path / "s" / "scenario.yaml", mission).world is not None


def test_a_null_scenario_is_the_default_world(tmp_path: Path, mission: Mission):
    """``~`` alone is an empty scenario, like an empty file."""
    (tmp_path / "s.yaml").write_text("~\n")
    assert load_scenario(tmp_path / "s.yaml", mission).obstacles == ()
