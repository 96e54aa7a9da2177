"""Mission files: what loads, and the one clear error (with line) for each way a file can be wrong."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from btnav.errors import MissionError
from btnav.formats.mission import load_mission
from tests.helpers import MISSIONS

BASE = """\
name: corridor
map:
  grid: |
    ....
    .#..
    ....
keypoints:
  home: [0, 0]
  a: [2, 3]
start: home
bearings: {forward: 0, right: 90, backward: 180, left: 270}
"""


def error_of(write_mission, text: str, name: str = "mission.yaml") -> MissionError:
    path = write_mission(text, name)
    with pytest.raises(MissionError) as info:
        load_mission(path)
    return info.value


def test_valid_mission_loads_with_defaults(write_mission):
    """A minimal mission loads, with the paper's defaults filled in."""
    m = load_mission(write_mission(BASE))
    assert m.name == "corridor"
    assert m.grid.shape == (3, 4)
    assert m.keypoints == {"home": (0, 0), "a": (2, 3)}
    assert m.start_cell == (0, 0) and m.start_facing == "forward"
    assert m.behaviour.heading_tolerance_deg == 2 and m.behaviour.obstacle_range_cm == 100
    assert m.behaviour.forward_pwm == 0.6 and m.behaviour.turn_pwm == 0.3
    assert m.cell_size_cm == 60.96


def test_ticks_per_cell_follows_the_paper(write_mission):
    """Ticks per cell = cell size / circumference x counts per revolution, doubled on both edges."""
    m = load_mission(write_mission(BASE + "robot: {wheel_circumference_cm: 20.42, encoder_counts_per_rev: 20}\n"))
    assert m.ticks_per_cell == pytest.approx(60.96 / 20.42 * 20)
    both = load_mission(write_mission(BASE + "robot: {edges: both}\n", "both.yaml"))
    assert both.ticks_per_cell == pytest.approx(2 * 60.96 / 20.4 * 20)


@pytest.mark.parametrize("path", sorted(MISSIONS.glob("*.yaml")), ids=lambda p: p.name)
def test_example_missions_load(path: Path):
    """Every shipped example mission is valid."""
    assert load_mission(path).keypoints


def test_grid_as_list_and_digits(write_mission):
    """A grid may be a list of rows and use 1/0 for blocked/free."""
    text = BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", "  grid: ['0000', '0100', '0000']\n")
    assert load_mission(write_mission(text)).grid.blocked[1, 1]


def test_grid_from_file_relative_to_mission(write_mission, tmp_path):
    """map.file is read relative to the mission file."""
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "m.txt").write_text("\n  ....\n  .#..\n  ....\n\n")
    text = BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", "  file: maps/m.txt\n")
    assert load_mission(write_mission(text)).grid.shape == (3, 4)


ERRORS = [
    # (name, text, line, field, words in the message)
    ("syntax", BASE + "behaviour: {forward_pwm: [1, }\n", 12, None, "YAML syntax"),
    ("not a mapping", "- a\n- b\n", 1, None, "not a list"),
    ("empty", "", 1, None, "empty"),
    ("only comments", "# nothing here\n", 1, None, "empty"),
    ("unknown top key", BASE + "behavior: {}\n", 12, "behavior", "did you mean 'behaviour'"),
    ("unknown nested key", BASE + "behaviour:\n  forwrd_pwm: 0.5\n", 13, "behaviour.forwrd_pwm", "forward_pwm"),
    ("duplicate key", BASE + "start: a\n", 12, "start", "duplicate key 'start' (first given on line 10)"),
    (
        "duplicate key point",
        BASE.replace("  a: [2, 3]\n", "  a: [2, 3]\n  a: [2, 2]\n"),
        10,
        "keypoints.a",
        "duplicate",
    ),
    (
        "missing bearings",
        BASE.replace("bearings: {forward: 0, right: 90, backward: 180, left: 270}\n", ""),
        1,
        "bearings",
        "missing required field",
    ),
    ("missing one bearing", BASE.replace(", left: 270", ""), 11, "bearings.left", "missing required field 'left'"),
    ("wrong type", BASE + "behaviour: {forward_pwm: fast}\n", 12, "behaviour.forward_pwm", "expected a number"),
    ("ragged rows", BASE.replace("    .#..\n", "    .#.\n"), 5, "map.grid", "row 1 has 3 cells"),
    ("unknown char", BASE.replace("    .#..\n", "    .x..\n"), 5, "map.grid", "unknown cell 'x'"),
    ("empty grid", BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", "  grid: ''\n"), 3, "map.grid", "empty"),
    ("grid and file", BASE.replace("map:\n", "map:\n  file: x.txt\n"), 3, "map", "exactly one of"),
    (
        "missing map file",
        BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", "  file: nope.txt\n"),
        3,
        "map.file",
        "no such file",
    ),
    ("outside", BASE.replace("a: [2, 3]", "a: [3, 3]"), 9, "keypoints.a", "outside the 3 x 4 grid"),
    ("blocked", BASE.replace("a: [2, 3]", "a: [1, 1]"), 9, "keypoints.a", "blocked cell"),
    ("same cell", BASE.replace("a: [2, 3]", "a: [0, 0]"), 9, "keypoints.a", "same cell as key point 'home'"),
    ("malformed coords", BASE.replace("a: [2, 3]", "a: [2, x]"), 9, "keypoints.a", "[row, col]"),
    ("three coords", BASE.replace("a: [2, 3]", "a: [2, 3, 1]"), 9, "keypoints.a", "[row, col]"),
    ("start unknown", BASE.replace("start: home", "start: hom"), 10, "start", "did you mean 'home'"),
    (
        "unreachable",
        BASE.replace("    .#..\n    ....\n", "    ####\n    ....\n"),
        9,
        "keypoints.a",
        "cannot be reached",
    ),
    ("bearing 360", BASE.replace("left: 270", "left: 360"), 11, "bearings.left", "< 360"),
    ("bearing negative", BASE.replace("forward: 0", "forward: -5"), 11, "bearings.forward", ">= 0"),
    (
        "bearing order",
        BASE.replace("right: 90, backward: 180", "right: 180, backward: 90"),
        11,
        "bearings",
        "clockwise",
    ),
    ("cell size zero", BASE.replace("map:\n", "map:\n  cell_size_cm: 0\n"), 3, "map.cell_size_cm", "> 0"),
    ("counts zero", BASE + "robot: {encoder_counts_per_rev: 0}\n", 12, "robot.encoder_counts_per_rev", "> 0"),
    ("pwm over 1", BASE + "behaviour: {forward_pwm: 1.5}\n", 12, "behaviour.forward_pwm", "<= 1"),
    ("pwm zero", BASE + "behaviour: {turn_pwm: 0}\n", 12, "behaviour.turn_pwm", "> 0"),
    ("negative time", BASE + "behaviour: {obstacle_wait_s: -1}\n", 12, "behaviour.obstacle_wait_s", ">= 0"),
    ("unknown tsp", BASE + "planner: {tsp: annealing}\n", 12, "planner.tsp", "did you mean 'anneal'"),
    ("float seed", BASE + "planner: {seed: 1.5}\n", 12, "planner.seed", "whole number"),
    ("bool seed", BASE + "planner: {seed: true}\n", 12, "planner.seed", "whole number"),
    ("edges", BASE + "robot: {edges: falling}\n", 12, "robot.edges", "rising, both"),
    ("motor pins", BASE + "drivers: {motors: {left: [5]}}\n", 12, "drivers.motors.left", "2 values"),
    ("python tag", BASE + "name: !!python/object/apply:os.system ['echo pwned']\n", 12, None, "not allowed"),
    ("start facing", BASE + "start_facing: north\n", 12, "start_facing", "forward, right, backward, left"),
    ("version", "version: 2\n" + BASE, 1, "version", "unsupported format version 2; this btnav reads version 1"),
    ("version as text", 'version: "1"\n' + BASE, 1, "version", "expected the number 1, got the text '1'"),
    (
        "start empty",
        BASE.replace("start: home", "start:"),
        10,
        "start",
        "expected the name of a key point, got nothing",
    ),
    ("start a list", BASE.replace("start: home", "start: [home]"), 10, "start", "the name of a key point, got a list"),
    ("start facing empty", BASE + "start_facing:\n", 12, "start_facing", "nothing (null) is not one of forward"),
    (
        "bearings close together",
        BASE.replace("right: 90, backward: 180, left: 270", "right: 10, backward: 20, left: 30"),
        11,
        "bearings.right",
        "forward 0 and right 10 are only 10° apart",
    ),
    (
        "file under grid",
        BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", "  grid: {file: maps/x.txt}\n"),
        3,
        "map.grid",
        "write file: directly under map: (beside cell_size_cm), not under grid:",
    ),
    (
        "pin shared with a default",
        BASE + "drivers: {encoders: {left: 5}}\n",
        12,
        "drivers.encoders.left",
        "pin 5 is also drivers.motors.left[0] (its default); each BCM pin drives one part",
    ),
    (
        "pins shared in the file",
        BASE + "drivers:\n  encoders: {left: 6}\n  motors: {left: [5, 6]}\n",
        14,
        "drivers.motors.left[1]",
        "pin 6 is also drivers.encoders.left;",
    ),
    (
        "pin of the compass's I2C bus",
        BASE + "drivers: {rangefinder: {trigger: 2}}\n",
        12,
        "drivers.rangefinder.trigger",
        "pin 2 is also SDA of I2C bus 1",
    ),
    ("merge key", BASE + "behaviour:\n  <<: {forward_pwm: 0.5}\n", 13, None, "merge keys (<<) are not supported"),
    (
        "empty int",
        BASE + 'behaviour: {forward_pwm: !!float ""}\n',
        12,
        "behaviour.forward_pwm",
        "cannot read '' as a number",
    ),
]


@pytest.mark.parametrize(("name", "text", "line", "field", "words"), ERRORS, ids=[e[0] for e in ERRORS])
def test_each_mistake_is_one_clear_error(write_mission, name, text, line, field, words):
    """Each malformed mission raises a MissionError at the right line and field, saying what is wrong."""
    err = error_of(write_mission, text)
    assert err.line == line, str(err)
    assert err.field == field, str(err)
    assert words in err.message, str(err)
    assert str(err).startswith(f"{err.file}:{line}")
    assert "\n" not in str(err)


def test_python_tag_never_runs(write_mission, tmp_path):
    """A !!python tag is refused before anything is constructed."""
    marker = tmp_path / "pwned"
    error_of(write_mission, BASE + f"name: !!python/object/apply:os.system ['touch {marker}']\n")
    assert not marker.exists()


def test_missing_file(tmp_path):
    """A missing file names the path."""
    with pytest.raises(MissionError, match="no such file") as info:
        load_mission(tmp_path / "nope.yaml")
    assert info.value.file.endswith("nope.yaml")


def test_directory(tmp_path):
    """A directory is refused as such."""
    with pytest.raises(MissionError, match="is a directory"):
        load_mission(tmp_path)


def test_binary_file(tmp_path):
    """A binary file is refused as such."""
    path = tmp_path / "m.yaml"
    path.write_bytes(b"\x7fELF\x00\x01\x02")
    with pytest.raises(MissionError, match="binary"):
        load_mission(path)


def test_not_utf8(tmp_path):
    """Text that is not UTF-8 gives the line of the bad byte."""
    path = tmp_path / "m.yaml"
    path.write_bytes(b"name: x\nmap: \xff\n")
    with pytest.raises(MissionError, match="UTF-8") as info:
        load_mission(path)
    assert info.value.line == 2


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads every file")
def test_unreadable_map_file(write_mission, tmp_path):
    """A map file without read permission is refused with its name."""
    (tmp_path / "m.txt").write_text("....\n")
    (tmp_path / "m.txt").chmod(0)
    text = BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", "  file: m.txt\n")
    assert "permission" in error_of(write_mission, text).message


def test_grid_over_size_limit_is_refused_before_allocating(write_mission):
    """A grid above 4,000,000 cells is refused from its row count and width alone."""
    rows = ", ".join(["'" + "." * 2001 + "'"] * 2000)
    text = BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", f"  grid: [{rows}]\n")
    assert "over the limit" in error_of(write_mission, text).message


def test_map_file_errors_point_into_the_map_file(write_mission, tmp_path):
    """A bad character in a map file is reported at that file's line."""
    (tmp_path / "m.txt").write_text("....\n....\n..?.\n")
    text = BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", "  file: m.txt\n")
    err = error_of(write_mission, text)
    assert err.file.endswith("m.txt") and err.line == 3


def test_grid_as_the_papers_2d_array(write_mission):
    """The paper's 2-D array of 0 and 1 is a grid too; a cell other than 0 or 1 is refused at its line."""
    text = BASE.replace(
        "  grid: |\n    ....\n    .#..\n    ....\n",
        "  grid:\n    - [0, 0, 0, 0]\n    - [0, 1, 0, 0]\n    - [0, 0, 0, 0]\n",
    )
    assert load_mission(write_mission(text)).grid.blocked[1, 1]
    err = error_of(write_mission, text.replace("[0, 1, 0, 0]", "[0, 2, 0, 0]"), "bad.yaml")
    assert (err.line, err.field) == (5, "map.grid[1][1]") and "0 (free) or 1 (blocked)" in err.message


def test_keypoints_named_by_numbers(write_mission):
    """Key points may be named by numbers (table 1, 2, ...), and start names one of them."""
    text = BASE.replace("  home: [0, 0]\n  a: [2, 3]\n", "  1: [0, 0]\n  2: [2, 3]\n").replace(
        "start: home", "start: 1"
    )
    m = load_mission(write_mission(text))
    assert m.keypoints == {"1": (0, 0), "2": (2, 3)} and m.start == "1"


def test_alias_bomb_is_refused_quickly(write_mission):
    """Nested aliases ("billion laughs") are walked once per node, not once per expansion."""
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    text = BASE + "\n".join(lines).replace("a0: &a0", "x0: &a0", 1) + "\nkeypoints2: *a9\n"
    err = error_of(write_mission, text)
    assert err.line == 17 and "aliases (*name) expand this" in err.message


def test_too_many_key_points_are_refused(write_mission, monkeypatch):
    """Over MAX_KEYPOINTS key points is one line at keypoints: the tour solvers' tables grow with their square."""
    import btnav.formats.mission as mission_module

    monkeypatch.setattr(mission_module, "MAX_KEYPOINTS", 1)
    exc = error_of(write_mission, BASE)
    assert (exc.line, exc.field) == (8, "keypoints") and "2 key points, over the limit of 1" in exc.message


def test_a_key_point_too_far_for_any_route_is_refused(write_mission, monkeypatch):
    """A key point so far from the start that the tour there and back passes MAX_ROUTE_CELLS: one line, at it."""
    import btnav.formats.mission as mission_module

    monkeypatch.setattr(mission_module, "MAX_ROUTE_CELLS", 9)
    exc = error_of(write_mission, BASE)  # a: [2, 3] is 5 steps from home
    assert (exc.line, exc.field) == (9, "keypoints.a") and "5 steps from 'home'" in exc.message
    monkeypatch.setattr(mission_module, "MAX_ROUTE_CELLS", 10)
    assert load_mission(write_mission(BASE)).keypoints["a"] == (2, 3)


def test_bearings_a_quarter_turn_apart_or_at_the_least_gap_load(write_mission):
    """Bearings that bend away from 90° load, down to the least gap (30°) between neighbours."""
    text = BASE.replace("right: 90, backward: 180, left: 270", "right: 30, backward: 180, left: 300")
    assert load_mission(write_mission(text)).bearings.right == 30


def test_numbers_with_an_exponent_load(write_mission):
    """``cell_size_cm: 6.096e1`` is 60.96 (under libyaml too)."""
    assert load_mission(write_mission(BASE.replace("map:\n", "map:\n  cell_size_cm: 6.096e1\n"))).cell_size_cm == 60.96


def test_pins_on_another_i2c_bus_are_free(write_mission):
    """With the compass on bus 0, BCM 2 and 3 are ordinary pins."""
    text = BASE + "drivers: {compass: {bus: 0}, rangefinder: {trigger: 2, echo: 3}}\n"
    assert load_mission(write_mission(text)).drivers.rangefinder.trigger == 2


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ('""', "needs a name"),
        ('"a\\nb"', "printable text on one line"),
        ('"\\e[31mred\\e[0m"', "without control characters"),
        ('"\\u2028x"', "printable text"),
        ('" a"', "cannot start or end with a space"),
        ('"a "', "cannot start or end with a space"),
        ('"x -> y"', "' -> ' separates key points"),
        ('"a\\\\"', "cannot hold a backslash"),
    ],
)
def test_hostile_key_point_names_are_refused(write_mission, name, words):
    """Key point names reach terminals, one-line reports and Graphviz: printable, trimmed, no ' -> '."""
    err = error_of(write_mission, BASE.replace("  a: [2, 3]", f"  {name}: [2, 3]"))
    assert err.line == 9 and err.field is not None and err.field.startswith("keypoints") and words in err.message
    assert len(str(err).splitlines()) == 1 and "\x1b" not in str(err)


def test_key_point_names_in_any_language_load(write_mission):
    """Printable names of any script, with inner spaces and arrows of other kinds, are fine."""
    text = BASE.replace("  a: [2, 3]", '  "Table 7 → café 🤖": [2, 3]')
    assert "Table 7 → café 🤖" in load_mission(write_mission(text)).keypoints


@pytest.mark.parametrize("path", sorted((MISSIONS / "scenarios").glob("*.yaml")), ids=lambda p: p.name)
def test_a_scenario_given_as_a_mission_says_so(path: Path):
    """``btnav check SCENARIO`` says it looks like a scenario and how to use one, not "missing 'map'"."""
    with pytest.raises(MissionError, match="this looks like a scenario .*use btnav run MISSION --scenario FILE"):
        load_mission(path)


@pytest.mark.parametrize(
    ("old", "new", "line", "column"),
    [
        ("    .#..\n", "    .x..\n", 5, 6),
        ("    .#..\n", "    .#.\n", 5, 8),
        ("    .#..\n", "      .x..\n", 5, 8),
        ("  grid: |\n    ....\n    .#..\n    ....\n", "  grid: ['0000', '0x00', '0000']\n", 3, 20),
        ("  grid: |\n    ....\n    .#..\n    ....\n", "  grid: [0000, 0x00, 0000]\n", 3, 17),
        ("  grid: |\n    ....\n    .#..\n    ....\n", "  grid:\n    - '....'\n    - '...x'\n", 5, 11),
        ("  grid: |\n    ....\n    .#..\n    ....\n", "  grid: [[0, 0, 0, 0], [0, 1, 0]]\n", 3, 24),
        ("  grid: |\n    ....\n    .#..\n    ....\n", "  grid: [[0, 0, 0], [0, 1, 0, 0]]\n", 3, 31),
    ],
    ids=[
        "block-cell",
        "block-ragged",
        "block-indented",
        "quoted-row",
        "plain-row",
        "block-list",
        "array-short",
        "array-long",
    ],
)
def test_grid_errors_carry_a_column(write_mission, old, new, line, column):
    """A grid error points at the cell: its line and its column in the file, whatever the grid's form."""
    err = error_of(write_mission, BASE.replace(old, new))
    assert (err.line, err.column, err.field) == (line, column, "map.grid"), str(err)


def test_a_tab_inside_the_grid_is_named(write_mission):
    """A tab inside a row ("row 1 has 5 cells") says the row holds a tab, at the tab."""
    err = error_of(write_mission, BASE.replace("    .#..\n", "    .#.\t.\n"))
    assert "the row holds a tab" in err.message and (err.line, err.column) == (5, 8)


def test_map_file_errors_carry_a_column(write_mission, tmp_path):
    """An unknown cell in a map file is reported at its line and column in the map file."""
    (tmp_path / "m.txt").write_text("....\n  ..?.\n....\n")
    err = error_of(write_mission, BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", "  file: m.txt\n"))
    assert (err.file, err.line, err.column) == (str(tmp_path / "m.txt"), 2, 5)


def test_a_map_file_with_cr_only_lines_counts_them(write_mission, tmp_path):
    """A CR-only map file loads, and its errors are on the line an editor shows."""
    (tmp_path / "m.txt").write_text("....\r.#..\r....\r")
    text = BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", "  file: m.txt\n")
    assert load_mission(write_mission(text)).grid.shape == (3, 4)
    (tmp_path / "m.txt").write_text("....\r.#..\r..?.\r")
    assert error_of(write_mission, text).line == 3


def test_a_cr_only_mission_loads_and_counts_its_lines(write_mission):
    """CR-only line endings (old Macs) load; an error is on the line an editor shows, not line 1."""
    assert load_mission(write_mission(BASE.replace("\n", "\r"))).grid.shape == (3, 4)
    err = error_of(write_mission, (BASE + "behavior: {}\n").replace("\n", "\r"))
    assert (err.line, err.column) == (12, 1)


@pytest.mark.parametrize("target", ["../secret.txt", "/etc/passwd", "link.txt"])
def test_a_map_file_outside_the_missions_folder_is_refused_unread(tmp_path, monkeypatch, target):
    """``map.file`` may not leave the mission's folder (after links): refused before reading, so an error
    never shows the shape or contents of /etc/passwd; BTNAV_MAP_ANYWHERE=1 from the user allows it."""
    monkeypatch.delenv("BTNAV_MAP_ANYWHERE", raising=False)
    (tmp_path / "secret.txt").write_text("....\n.#..\n....\n")
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "link.txt").symlink_to(tmp_path / "secret.txt")
    path = tmp_path / "m" / "mission.yaml"
    path.write_text(BASE.replace("  grid: |\n    ....\n    .#..\n    ....\n", f"  file: {target}\n"))
    with pytest.raises(MissionError) as info:
        load_mission(path)
    assert "outside the mission's folder" in info.value.message and info.value.field == "map.file"
    assert "cells" not in info.value.message and "#" not in info.value.message  # nothing of the file
    if target != "/etc/passwd":
        monkeypatch.setenv("BTNAV_MAP_ANYWHERE", "1")
        assert load_mission(path).grid.shape == (3, 4)


def test_tree_names_a_file_beside_the_mission_and_its_bytes_are_in_the_digest(write_mission, tmp_path):
    """tree: is relative to the mission; its bytes are read once and change the digest (checkpoints, traces)."""
    (tmp_path / "t.xml").write_text('<root BTCPP_format="4"/>')
    with_tree = load_mission(write_mission(BASE + "tree: t.xml\n"))
    assert with_tree.tree is not None and with_tree.tree.data == b'<root BTCPP_format="4"/>'
    assert with_tree.tree.path == str(tmp_path / "t.xml")
    before = with_tree.digest
    (tmp_path / "t.xml").write_text('<root BTCPP_format="4" />')
    assert load_mission(tmp_path / "mission.yaml").digest != before
    assert load_mission(write_mission(BASE, "plain.yaml")).tree is None


@pytest.mark.parametrize(
    ("value", "wanted"),
    [
        ("../t.xml", "'../t.xml' is outside the mission's folder"),
        ("/etc/hostname", "is outside the mission's folder"),
        ("missing.xml", "tree file 'missing.xml': no such file"),
        ("3", "expected the path of a BehaviorTree.CPP XML file"),
    ],
)
def test_a_tree_file_that_cannot_be_used_is_one_line(write_mission, value, wanted):
    """Outside the mission's folder, missing, or not a path: one error at the tree: line."""
    error = error_of(write_mission, BASE + f"tree: {value}\n")
    assert error.field == "tree" and error.line == BASE.count("\n") + 1 and wanted in str(error)


@pytest.mark.parametrize("name", ["a{b", "c}", "x__DOT__y", "__const_z"])
def test_a_key_point_name_the_tree_cannot_hold_is_refused(write_mission, name):
    """Braces (a {reference} in BehaviorTree.CPP XML) and py_trees' parser's own markers: one line at the name."""
    error = error_of(write_mission, BASE.replace("  a: [2, 3]", f'  "{name}": [2, 3]'))
    assert error.line == 9 and error.field == f"keypoints.{name}" and "cannot hold" in error.message
