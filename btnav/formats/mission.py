"""Mission files: YAML -> :class:`Mission` (frozen dataclasses), every error with file:line and field.

The dataclasses below are the single source of truth for the format: the loader validates against
their fields' metadata and ``btnav schema`` generates the JSON Schema from the same metadata.
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import yaml

from btnav.angles import MIN_BEARING_GAP_DEG, bearing_gaps
from btnav.errors import MissionError
from btnav.formats.btxml import MAX_TREE_BYTES, RESERVED_IN_VALUES, TreeFile
from btnav.formats.files import read_bounded
from btnav.formats.rosmap import load_ros_grid
from btnav.formats.yamlspec import (
    Document,
    build,
    did_you_mean,
    editor_lines,
    is_null,
    join,
    json_schema,
    kind_of,
    quoted,
    read_text,
    spec,
)
from btnav.planning.distances import distance_field
from btnav.planning.grid import CLOCKWISE, Cell, Grid, GridSyntaxError, parse_rows
from btnav.planning.route import MAX_ROUTE_CELLS

FORMAT_VERSION = 1
MAX_GRID_CELLS = 4_000_000
#: The most key points a mission may have: the tour solvers hold a few n x n tables (1000: about 100 MB).
MAX_KEYPOINTS = 1000
Facing = Literal["forward", "right", "backward", "left"]
#: The constraints of a field that is a GPIO pin (BCM numbering); ``pin`` marks it for the shared-pin check.
_BCM_PIN: dict[str, Any] = {"minimum": 0, "maximum": 53, "pin": True}


@dataclass(frozen=True)
class Bearings:
    """Compass bearings measured on site for the map's four directions (need not be 90° apart)."""

    forward: float = spec(
        doc="bearing when facing map-forward (row - 1)", required=True, minimum=0, exclusive_maximum=360
    )
    right: float = spec(doc="bearing when facing map-right (col + 1)", required=True, minimum=0, exclusive_maximum=360)
    backward: float = spec(
        doc="bearing when facing map-backward (row + 1)", required=True, minimum=0, exclusive_maximum=360
    )
    left: float = spec(doc="bearing when facing map-left (col - 1)", required=True, minimum=0, exclusive_maximum=360)

    def of(self, direction: str) -> float:
        """The bearing of a map direction name."""
        return float(getattr(self, direction))


@dataclass(frozen=True)
class PlannerConfig:
    """How the key points are ordered into a tour."""

    tsp: Literal["auto", "exact", "anneal", "nearest"] = spec(
        "auto", doc="tour solver: exact (Held-Karp) for small missions, anneal (simulated annealing), nearest"
    )
    seed: int = spec(0, doc="random seed of the annealer; the same seed gives the same tour")
    time_limit_s: float | None = spec(None, doc="stop annealing after this long", exclusive_minimum=0)


@dataclass(frozen=True)
class BehaviourConfig:
    """The tunables of the behaviour tree (defaults from the paper)."""

    heading_tolerance_deg: float = spec(
        2.0, doc="aligned when the compass is within this of the bearing", exclusive_minimum=0, maximum=15
    )
    obstacle_range_cm: float = spec(
        100.0, doc="ultrasonic readings at or beyond this are not trusted (clear)", exclusive_minimum=0
    )
    obstacle_wait_s: float = spec(
        5.0, doc="wait this long for a moving obstacle before trying right / left / back", minimum=0
    )
    stop_margin_cm: float = spec(
        15.0, doc="blocked = reading < distance still to drive in this cell + margin", minimum=0
    )
    forward_pwm: float = spec(0.6, doc="PWM duty cycle when driving forward", exclusive_minimum=0, maximum=1)
    turn_pwm: float = spec(0.3, doc="PWM duty cycle when turning in place", exclusive_minimum=0, maximum=1)
    min_turn_pwm: float = spec(
        0.2,
        doc="the least PWM a turn in place uses (below its dead band a motor does not turn at all); a turn "
        "never lowers its PWM below it, and raises it when the heading stops moving",
        exclusive_minimum=0,
        maximum=1,
    )
    compass_timeout_s: float = spec(
        2.0, doc="compass (or a failing ultrasonic) unreadable this long: the mission fails", minimum=0
    )
    range_timeout_s: float = spec(
        0.5,
        doc="an ultrasonic silent (no reading at all) this long is a sensor fault, not a clear way: the robot "
        "stops, and the mission fails if it stays silent for compass_timeout_s more",
        exclusive_minimum=0,
    )
    drive_speed_cm_s: float | None = spec(
        60.0,
        doc="the speed to hold when driving: the PWM rises or falls from forward_pwm until the encoders read "
        "it (what the paper's PWM 60 gives on the simulator's motors); null: always forward_pwm",
        exclusive_minimum=0,
    )
    turn_speed_deg_s: float | None = spec(
        54.0,
        doc="the rate to turn in place at, away from the target: the PWM rises or falls from turn_pwm until "
        "the compass turns this fast (what PWM 30 gives on the simulator's motors); null: always turn_pwm",
        exclusive_minimum=0,
    )
    relocalise_sd_cm: float = spec(
        12.0,
        doc="when the position estimate spreads wider than this across the way ahead beside a wall (too wide "
        "to hold the centre line: 2.5 spreads are half a 2 ft cell), or the map stops fitting the readings, "
        "the robot stops and sweeps a full turn to find itself again",
        exclusive_minimum=0,
    )
    encoder_timeout_s: float = spec(
        2.0,
        doc="driving forward with no encoder ticks this long: the mission fails (stuck wheels)",
        exclusive_minimum=0,
    )
    blocked_ttl_s: float = spec(60.0, doc="a cell seen blocked at run time is avoided this long", minimum=0)
    mission_timeout_s: float = spec(
        1800.0, doc="the mission fails when it has not finished by then", exclusive_minimum=0
    )


@dataclass(frozen=True)
class RobotConfig:
    """Wheel and encoder geometry: how many encoder ticks one cell takes."""

    wheel_circumference_cm: float = spec(20.4, doc="circumference of the encoder wheels", exclusive_minimum=0)
    encoder_counts_per_rev: int = spec(20, doc="slots (or counts) per wheel revolution", exclusive_minimum=0)
    edges: Literal["rising", "both"] = spec("rising", doc="count rising edges only, or both edges (twice the ticks)")
    ultrasonic_cone_deg: float = spec(
        15.0, doc="beam width of the ultrasonic sensor (HC-SR04: 15)", minimum=0, maximum=90
    )
    track_width_cm: float = spec(
        15.0, doc="distance between the two wheels (how far a turn in place rolls them)", exclusive_minimum=0
    )
    speed_cm_s: float = spec(
        100.0,
        doc="forward speed at PWM 1.0, measured (proportional to PWM; default: the simulator's), for time estimates",
        exclusive_minimum=0,
    )
    turn_rate_deg_s: float = spec(
        180.0,
        doc="turning speed in place at PWM 1.0, measured (proportional to PWM; default: the simulator's)",
        exclusive_minimum=0,
    )

    @property
    def counts_per_rev(self) -> int:
        """Encoder counts per wheel revolution as counted: the slots, twice over when both edges count."""
        return self.encoder_counts_per_rev * (2 if self.edges == "both" else 1)


@dataclass(frozen=True)
class CompassWiring:
    """The I2C compass."""

    chip: Literal["auto", "hmc5883l", "qmc5883l"] = spec("auto", doc="compass chip; auto probes 0x1E then 0x0D")
    bus: int = spec(1, doc="I2C bus number (/dev/i2c-N)", minimum=0)
    address: int | None = spec(
        None, doc="7-bit I2C address (default 0x1E for HMC5883L, 0x0D for QMC5883L)", minimum=0, maximum=127
    )
    declination_deg: float = spec(0.0, doc="magnetic declination added to the heading", minimum=-180, maximum=180)
    offsets: tuple[float, float] = spec((0.0, 0.0), doc="hard-iron offsets (x, y), from btnav calibrate compass")
    scales: tuple[float, float] = spec(
        (1.0, 1.0), doc="soft-iron scales (x, y), from btnav calibrate compass", exclusive_minimum=0
    )
    flip: bool = spec(False, doc="the board is mounted upside down (chip facing the floor): mirror the heading")


@dataclass(frozen=True)
class RangefinderWiring:
    """The HC-SR04 ultrasonic sensor (BCM pin numbers)."""

    trigger: int = spec(23, doc="BCM pin of TRIG", **_BCM_PIN)
    echo: int = spec(24, doc="BCM pin of ECHO (through a 5 V -> 3.3 V divider)", **_BCM_PIN)
    max_distance_m: float = spec(4.0, doc="longest distance reported", exclusive_minimum=0, maximum=4)
    queue_len: int = spec(
        3, doc="readings in the median filter (gpiozero's default 9 is too slow)", minimum=1, maximum=30
    )


@dataclass(frozen=True)
class EncoderWiring:
    """The wheel encoders (BCM pin numbers)."""

    left: int = spec(17, doc="BCM pin of the left encoder (channel A)", **_BCM_PIN)
    right: int = spec(27, doc="BCM pin of the right encoder (channel A)", **_BCM_PIN)
    left_b: int | None = spec(None, doc="channel B of the left encoder, for quadrature", **_BCM_PIN)
    right_b: int | None = spec(None, doc="channel B of the right encoder, for quadrature", **_BCM_PIN)
    bounce_ms: float | None = spec(
        None,
        doc="debounce of the encoder inputs in ms (1 suits chattering slot sensors); keep it under half a slot's "
        "time at full speed",
        minimum=0,
        maximum=20,
    )


@dataclass(frozen=True)
class MotorWiring:
    """The two DC motors through an H-bridge (BCM pin numbers)."""

    left: tuple[int, int] = spec((5, 6), doc="left motor [forward pin, backward pin]", **_BCM_PIN)
    right: tuple[int, int] = spec((13, 19), doc="right motor [forward pin, backward pin]", **_BCM_PIN)
    enable: tuple[int, int] | None = spec(None, doc="[left, right] enable pins, when the bridge has them", **_BCM_PIN)


@dataclass(frozen=True)
class DriversConfig:
    """The Pi wiring, used with --driver pi; the simulator needs none of it."""

    compass: CompassWiring = spec(CompassWiring(), doc="the I2C compass")
    rangefinder: RangefinderWiring = spec(RangefinderWiring(), doc="the ultrasonic sensor")
    encoders: EncoderWiring = spec(EncoderWiring(), doc="the wheel encoders")
    motors: MotorWiring = spec(MotorWiring(), doc="the motors")


@dataclass(frozen=True)
class MapConfig:
    """The grid map: one cell is 2 x 2 ft in the paper."""

    cell_size_cm: float = spec(60.96, doc="side of one grid cell", exclusive_minimum=0)
    occupied_fraction: float = spec(
        0.0,
        doc="with 'ros': a cell is blocked when more than this share of it is occupied or unknown",
        minimum=0,
        exclusive_maximum=1,
    )


@dataclass(frozen=True, eq=False)
class Mission:
    """A validated mission: the map, the key points, the start and everything needed to drive it."""

    name: str
    grid: Grid
    cell_size_cm: float
    keypoints: dict[str, Cell]
    start: str
    start_facing: Facing
    bearings: Bearings
    planner: PlannerConfig = PlannerConfig()
    behaviour: BehaviourConfig = BehaviourConfig()
    robot: RobotConfig = RobotConfig()
    drivers: DriversConfig = DriversConfig()
    tree: TreeFile | None = None
    path: str | None = None
    digest: str = ""

    @property
    def start_cell(self) -> Cell:
        return self.keypoints[self.start]

    @property
    def ticks_per_cell(self) -> float:
        """Encoder ticks in one cell: cell size / circumference x counts per revolution."""
        return self.cell_size_cm / self.robot.wheel_circumference_cm * self.robot.counts_per_rev


# --- loading --------------------------------------------------------------------------------------

_TOP_FIELDS = [
    "version",
    "name",
    "map",
    "keypoints",
    "start",
    "start_facing",
    "bearings",
    "planner",
    "behaviour",
    "robot",
    "drivers",
    "tree",
]
_REQUIRED = {
    "map": "the grid map",
    "keypoints": "the cells to visit",
    "start": "the key point to start from",
    "bearings": "the compass bearing of each map direction",
}


def load_mission(path: str | Path) -> Mission:
    """Read and validate a mission file; every problem is a :class:`MissionError` with file:line."""
    doc = Document(path, "mission")
    entries = doc.mapping(doc.root, "")
    _refuse_a_scenario(doc, entries)
    doc.unknown_keys(entries, _TOP_FIELDS, "")
    for name, what in _REQUIRED.items():
        if name not in entries:
            raise doc.error(f"missing required field {name!r} ({what})", node=doc.root, field=name)

    def node(name: str) -> yaml.Node | None:
        return entries[name][1] if name in entries else None

    if (version := node("version")) is not None:
        value = doc.scalar(version, "version")
        if type(value) is not int:
            raise doc.error(
                f"expected the number {FORMAT_VERSION}, got {kind_of(version)}", node=version, field="version"
            )
        if value != FORMAT_VERSION:
            raise doc.error(
                f"unsupported format version {value}; this btnav reads version {FORMAT_VERSION}",
                node=version,
                field="version",
            )
    name = Path(path).stem
    if (name_node := node("name")) is not None:
        name = doc.scalar(name_node, "name")
        if not isinstance(name, str) or not name.strip() or not name.isprintable():
            raise doc.error("expected a non-empty name on one line", node=name_node, field="name")
    grid, cell_size_cm, map_digest = _load_map(doc, entries["map"][1])
    keypoints, keypoint_nodes = _load_keypoints(doc, entries["keypoints"][1], grid)
    start_node = entries["start"][1]
    if is_null(start_node) or not isinstance(start_node, yaml.ScalarNode):
        got = "nothing" if is_null(start_node) else kind_of(start_node)
        raise doc.error(f"expected the name of a key point, got {got}", node=start_node, field="start")
    start = doc.scalar(start_node, "start")
    if start_node.tag == "tag:yaml.org,2002:int":
        start = start_node.value  # a key point named by a number
    if start not in keypoints:
        raise doc.error(
            f"{quoted(str(start))} is not a key point{did_you_mean(str(start), list(keypoints))}; "
            f"use one of {', '.join(keypoints)}",
            node=start_node,
            field="start",
        )
    start_facing: Facing = "forward"
    if (facing_node := node("start_facing")) is not None:
        start_facing = doc.scalar(facing_node, "start_facing")
        if start_facing not in CLOCKWISE:
            shown = quoted(start_facing) if isinstance(start_facing, str) else kind_of(facing_node)
            raise doc.error(
                f"{shown} is not one of {', '.join(CLOCKWISE)}{did_you_mean(str(start_facing), list(CLOCKWISE))}",
                node=facing_node,
                field="start_facing",
            )
    bearings = build(doc, Bearings, entries["bearings"][1], "bearings")
    _check_bearing_order(doc, bearings, entries["bearings"][1])
    _check_reachable(doc, grid, keypoints, keypoint_nodes, start)
    sections = {name: build(doc, cls, n, name) for name, cls in _SECTIONS.items() if (n := node(name)) is not None}
    _check_pins(doc, sections.get("drivers", DriversConfig()), node("drivers"))
    tree = _load_tree(doc, tree_node) if (tree_node := node("tree")) is not None else None
    digest = hashlib.sha256(doc.text.encode() + map_digest + (tree.data if tree is not None else b"")).hexdigest()
    return Mission(
        name=name,
        grid=grid,
        cell_size_cm=cell_size_cm,
        keypoints=keypoints,
        start=start,
        start_facing=start_facing,
        bearings=bearings,
        tree=tree,
        path=str(path),
        digest=digest,
        **sections,
    )


def _load_tree(doc: Document, node: yaml.Node) -> TreeFile:
    """The tree file ``tree:`` names, kept inside the mission's folder as map files are, read whole (what
    is in it is checked when the tree is built, against the node types)."""
    path = doc.include(node, "tree", "BehaviorTree.CPP XML file")

    def error(message: str) -> MissionError:
        return doc.error(f"tree file {quoted(node.value)}: {message}", node=node, field="tree")

    return TreeFile(str(path), read_bounded(path, "BehaviorTree.CPP XML file", MAX_TREE_BYTES, error))


_SECTIONS: dict[str, type] = {
    "planner": PlannerConfig,
    "behaviour": BehaviourConfig,
    "robot": RobotConfig,
    "drivers": DriversConfig,
}


#: Where a grid error goes: (row, column) of the rows as given (0-based, either None) -> a MissionError.
Locate = Callable[[int | None, int | None], MissionError]


def load_grid(doc: Document, node: yaml.Node, path: str) -> tuple[Grid, bytes]:
    """A grid from ``grid: |`` (block text), ``grid: [rows]`` or ``file: PATH`` given under ``node``.

    Shared by missions and scenarios; returns the grid and the bytes it was read from. Every error
    names the line and column of the cell in the file it is in.
    """
    entries = doc.mapping(node, path)
    grid_node = entries["grid"][1] if "grid" in entries else None
    if isinstance(grid_node, yaml.MappingNode) and any(k.value == "file" for k, _ in grid_node.value):
        beside = " (beside cell_size_cm)" if path == "map" else ""
        raise doc.error(
            f"write file: directly under {path}:{beside}, not under grid:", node=grid_node, field=join(path, "grid")
        )
    if ("grid" in entries) == ("file" in entries):
        raise doc.error("give exactly one of 'grid' (the rows) or 'file' (a map file)", node=node, field=path)
    if grid_node is None:
        return _grid_file(doc, entries["file"][1], join(path, "file"))
    gpath = join(path, "grid")
    if isinstance(grid_node, yaml.SequenceNode):
        return _grid_list(doc, grid_node, gpath)
    text = doc.scalar(grid_node, gpath)
    if not isinstance(text, str):
        raise doc.error(
            "expected the grid rows as a block of text (grid: |) or a list of rows", node=grid_node, field=gpath
        )
    rows = editor_lines(text)
    # A block scalar ('|') starts its text on the line after the indicator; others on the same line.
    style = grid_node.style if isinstance(grid_node, yaml.ScalarNode) else None
    literal = style == "|"
    first, _ = doc.position(grid_node.start_mark.index)
    first += 1 if style in ("|", ">") else 0
    source = editor_lines(doc.text[grid_node.start_mark.index : grid_node.end_mark.index])[1:] if literal else []

    def where(r: int | None, c: int | None) -> MissionError:
        if r is None:
            return doc.error("", node=grid_node, field=gpath)
        # in a literal block each row is its source line without the indentation; a one-line scalar
        # (plain or quoted, without escapes) holds its single row from its start (after the quote)
        column = None if c is None or r >= len(source) else len(source[r]) - len(rows[r]) + c + 1
        start, end = grid_node.start_mark, grid_node.end_mark
        one_line = start.line == end.line and "\\" not in doc.text[start.index : end.index]
        if not literal and c is not None and r == 0 and one_line:
            column = start.column + 1 + (1 if style in ("'", '"') else 0) + c
        return MissionError("", file=doc.file, line=first + r, column=column, field=gpath)

    return _parse(rows, where), "\n".join(rows).encode()


def _grid_file(doc: Document, file_node: yaml.Node, fpath: str) -> tuple[Grid, bytes]:
    """``file: PATH``: a map text file beside the mission (or scenario), errors pointing into it."""
    map_path = doc.include(file_node, fpath, "map file")
    try:
        text = read_text(map_path, str(map_path), "map text file")
    except MissionError as exc:
        raise doc.error(f"map file {quoted(file_node.value)}: {exc.message}", node=file_node, field=fpath) from None

    def where(r: int | None, c: int | None) -> MissionError:
        if r is None:
            return doc.error("", node=file_node, field=fpath)
        return MissionError("", file=str(map_path), line=r + 1, column=None if c is None else c + 1, field=fpath)

    return _parse(editor_lines(text), where), text.encode()


def _grid_list(doc: Document, grid_node: yaml.SequenceNode, gpath: str) -> tuple[Grid, bytes]:
    """``grid: [rows]``: text rows, or the paper's 2-D array of 0 and 1."""
    items = doc.sequence(grid_node, gpath)
    rows = []
    for i, item in enumerate(items):
        if isinstance(item, yaml.SequenceNode):  # the paper's 2-D array: [[0, 1, 0], ...]
            rows.append(_array_row(doc, item, join(gpath, i)))
            continue
        row = doc.scalar(item, join(gpath, i))
        if isinstance(row, int) and not isinstance(row, bool):
            row = item.value  # a row like 0010 written unquoted
        if not isinstance(row, str):
            raise doc.error("each grid row is a text of '.' and '#'", node=item, field=join(gpath, i))
        rows.append(row)

    def where(r: int | None, c: int | None) -> MissionError:
        item = items[r] if r is not None and r < len(items) else grid_node
        if isinstance(item, yaml.SequenceNode) and item is not grid_node:  # a cell of the 2-D array
            cell = item.value[c] if c is not None and c < len(item.value) else item
            return doc.error("", node=cell, field=gpath)
        located = doc.error("", node=item, field=gpath)
        if c is not None and located.column is not None and item is not grid_node:
            located.column += c + (1 if isinstance(item, yaml.ScalarNode) and item.style in ("'", '"') else 0)
        return located

    return _parse(rows, where), "\n".join(rows).encode()


def _array_row(doc: Document, node: yaml.SequenceNode, path: str) -> str:
    """One row of a grid written as numbers, 0 (free) and 1 (blocked), as a text row."""
    out = []
    for j, cell in enumerate(node.value):
        value = doc.scalar(cell, join(path, j))
        if isinstance(value, bool) or value not in (0, 1):
            raise doc.error(f"expected 0 (free) or 1 (blocked), got {kind_of(cell)}", node=cell, field=join(path, j))
        out.append(str(value))
    return "".join(out)


def _parse(rows: list[str], where: Locate) -> Grid:
    """Parse rows, turning a GridSyntaxError into a MissionError at the row and column it is about."""
    lead = next((i for i, r in enumerate(rows) if r.strip()), 0)
    try:
        return Grid(parse_rows(rows, max_cells=MAX_GRID_CELLS))
    except GridSyntaxError as exc:
        message = str(exc)
        if exc.row is None:
            located = where(None, None)
        else:
            raw = rows[exc.row + lead]
            column = None if exc.col is None else exc.col + len(raw) - len(raw.lstrip())
            if "\t" in raw.strip():
                message += "; the row holds a tab: write the cells as '.' and '#' (indent with spaces)"
                column = len(raw) - len(raw.lstrip()) + raw.strip().index("\t")
            located = where(exc.row + lead, column)
        located.message = message
        located.args = (message,)
        raise located from None


def _load_map(doc: Document, node: yaml.Node) -> tuple[Grid, float, bytes]:
    entries = doc.mapping(node, "map")
    doc.unknown_keys(entries, ["cell_size_cm", "occupied_fraction", "grid", "file", "ros"], "map")
    sized = [entries[k] for k in ("cell_size_cm", "occupied_fraction") if k in entries]
    mapping = yaml.MappingNode("tag:yaml.org,2002:map", sized, node.start_mark, node.end_mark)
    config = build(doc, MapConfig, mapping, "map")
    if "ros" in entries:
        return _load_ros_map(doc, entries, config)
    if "occupied_fraction" in entries:
        raise doc.error(
            "only a ROS map ('ros') is downsampled; leave occupied_fraction out",
            node=entries["occupied_fraction"][0],
            field="map.occupied_fraction",
        )
    if "grid" not in entries and "file" not in entries:
        raise doc.error(
            "give one of 'grid' (the rows), 'file' (a map file) or 'ros' (a ROS map's YAML)", node=node, field="map"
        )
    grid, raw = load_grid(doc, node, "map")
    return grid, config.cell_size_cm, raw


def _load_ros_map(
    doc: Document, entries: dict[str, tuple[yaml.Node, yaml.Node]], config: MapConfig
) -> tuple[Grid, float, bytes]:
    """``map: {ros: FILE.yaml}``: a map_server map (relative to the mission) downsampled to the cells."""
    ros_node = entries["ros"][1]
    if "grid" in entries or "file" in entries:
        raise doc.error("give one of 'grid', 'file' or 'ros', not several", node=entries["ros"][0], field="map")
    yaml_path = doc.include(ros_node, "map.ros", "ROS map YAML file (map_server's)")
    try:
        grid, raw = load_ros_grid(yaml_path, config.cell_size_cm, config.occupied_fraction, MAX_GRID_CELLS)
    except MissionError as exc:
        if exc.line is not None:  # inside the ROS map's YAML: that is where the fix goes
            raise
        raise doc.error(f"{exc.file}: {exc.message}", node=ros_node, field="map.ros") from None
    return grid, config.cell_size_cm, raw


def _load_keypoints(doc: Document, node: yaml.Node, grid: Grid) -> tuple[dict[str, Cell], dict[str, yaml.Node]]:
    entries = doc.mapping(node, "keypoints", numbers_as_names=True)
    if not entries:
        raise doc.error("no key points; name at least the start, e.g. home: [0, 0]", node=node, field="keypoints")
    if len(entries) > MAX_KEYPOINTS:
        raise doc.error(
            f"{len(entries)} key points, over the limit of {MAX_KEYPOINTS}; split the mission into smaller ones",
            node=node,
            field="keypoints",
        )
    keypoints: dict[str, Cell] = {}
    nodes: dict[str, yaml.Node] = {}
    by_cell: dict[Cell, str] = {}
    for name, (key_node, value) in entries.items():
        path = join("keypoints", name)
        if (problem := _name_problem(name)) is not None:
            raise doc.error(problem, node=key_node, field=path)
        items = value.value if isinstance(value, yaml.SequenceNode) else None
        coords = [doc.scalar(n, path) for n in items] if items is not None and len(items) == 2 else None
        if coords is None or any(isinstance(c, bool) or not isinstance(c, int) for c in coords):
            raise doc.error("expected [row, col], two whole numbers", node=value, field=path)
        cell = (coords[0], coords[1])
        if not grid.in_bounds(cell):
            raise doc.error(
                f"{list(cell)} is outside the {grid.rows} x {grid.cols} grid "
                f"(rows 0..{grid.rows - 1}, cols 0..{grid.cols - 1})",
                node=value,
                field=path,
            )
        if not grid.is_free(cell):
            raise doc.error(f"{list(cell)} is a blocked cell; key points must be on free cells", node=value, field=path)
        if cell in by_cell:
            raise doc.error(f"{list(cell)} is the same cell as key point {by_cell[cell]!r}", node=value, field=path)
        by_cell[cell] = name
        keypoints[name] = cell
        nodes[name] = value
    return keypoints, nodes


def _name_problem(name: str) -> str | None:
    """Why ``name`` cannot name a key point (it reaches terminals, reports and Graphviz), or None."""
    if not name:
        return "a key point needs a name (the key is empty)"
    if not name.isprintable():
        return f"{quoted(name)}: key point names are printable text on one line, without control characters"
    if name != name.strip():
        return f"{quoted(name)}: a key point name cannot start or end with a space"
    if " -> " in name:
        return f"{quoted(name)}: ' -> ' separates key points in the plan and the report; use another name"
    if "\\" in name:
        return f"{quoted(name)}: a key point name cannot hold a backslash"
    if reserved := [r for r in RESERVED_IN_VALUES if r in name]:
        return (
            f"{quoted(name)}: a key point name cannot hold {' or '.join(reserved)} (the tree's BehaviorTree.CPP XML "
            "writes {name} for references, and py_trees' parser keeps __DOT__ and __const_ for itself)"
        )
    return None


def _check_bearing_order(doc: Document, bearings: Bearings, node: yaml.Node) -> None:
    """The four bearings must go round clockwise (forward, right, backward, left), as a compass does, with
    neighbours at least :data:`MIN_BEARING_GAP_DEG` apart (they are about 90° apart on any robot)."""
    values = [bearings.of(d) for d in CLOCKWISE]
    gaps = bearing_gaps(values)
    for i, gap in enumerate(gaps or []):
        if gap < MIN_BEARING_GAP_DEG:
            one, other = CLOCKWISE[i], CLOCKWISE[(i + 1) % 4]
            raise doc.error(
                f"{one} {values[i]:g} and {other} {values[(i + 1) % 4]:g} are only {gap:g}° apart; neighbouring "
                f"directions are about 90° apart (at least {MIN_BEARING_GAP_DEG:g}°): measure them again "
                "(btnav calibrate bearings MISSION --write)",
                node=doc.mapping(node, "bearings")[other][1],
                field=join("bearings", other),
            )
    if gaps is None:
        shown = ", ".join(f"{d} {v:g}" for d, v in zip(CLOCKWISE, values))
        raise doc.error(
            f"the bearings must grow clockwise from forward to right to backward to left "
            f"(got {shown}); measure each direction again (anticlockwise bearings usually mean the compass "
            f"board is upside down: set drivers.compass.flip: true, then measure again)",
            node=node,
            field="bearings",
        )


#: BCM pins of I2C bus 1 (the compass's usual bus): no other part may use them.
_I2C1_PINS = {2: "SDA of I2C bus 1 (the compass's bus)", 3: "SCL of I2C bus 1 (the compass's bus)"}


def _pins(drivers: DriversConfig) -> Iterator[tuple[str, int]]:
    """(field path, BCM pin) of every GPIO pin the wiring uses."""
    for part in ("rangefinder", "encoders", "motors"):
        wiring = getattr(drivers, part)
        for f in dataclasses.fields(wiring):
            value = getattr(wiring, f.name)
            if not f.metadata.get("pin") or value is None:
                continue
            if isinstance(value, tuple):
                yield from ((f"drivers.{part}.{f.name}[{i}]", pin) for i, pin in enumerate(value))
            else:
                yield f"drivers.{part}.{f.name}", value


def _check_pins(doc: Document, drivers: DriversConfig, node: yaml.Node | None) -> None:
    """Each GPIO pin drives one part: a shared pin would only fail at run time (gpiozero's GPIOPinInUse).

    The pins left at their defaults are taken first, so the error points at a pin written in the file.
    """
    written = {path: n for path, n in _pin_nodes(doc, node)}
    uses: dict[int, str] = dict(_I2C1_PINS) if drivers.compass.bus == 1 else {}
    for path, pin in sorted(_pins(drivers), key=lambda item: item[0] in written):
        if pin in uses:
            other = uses[pin] + ("" if uses[pin] in written or pin in _I2C1_PINS else " (its default)")
            raise doc.error(
                f"pin {pin} is also {other}; each BCM pin drives one part",
                node=written.get(path, node),
                field=path,
            )
        uses[pin] = path


def _pin_nodes(doc: Document, node: yaml.Node | None) -> Iterator[tuple[str, yaml.Node]]:
    """(field path, node) of every pin written under ``drivers:`` (already checked by build)."""
    if node is None:
        return
    for part, (_, part_node) in doc.mapping(node, "drivers").items():
        for name, (_, value) in doc.mapping(part_node, join("drivers", part)).items():
            if isinstance(value, yaml.SequenceNode):
                yield from ((f"drivers.{part}.{name}[{i}]", n) for i, n in enumerate(value.value))
            else:
                yield f"drivers.{part}.{name}", value


def _refuse_a_scenario(doc: Document, entries: dict[str, tuple[yaml.Node, yaml.Node]]) -> None:
    """A scenario given where a mission goes: say so, rather than "missing required field 'map'"."""
    from btnav.formats.scenario import Scenario  # scenario.py imports this module

    fields = {f.name for f in dataclasses.fields(Scenario)} - {"path"}
    if entries and all(key in fields for key in entries):
        raise doc.error(
            "this looks like a scenario (a simulated world), not a mission; use btnav run MISSION --scenario FILE",
            node=next(iter(entries.values()))[0],
        )


def _check_reachable(
    doc: Document, grid: Grid, keypoints: dict[str, Cell], nodes: dict[str, yaml.Node], start: str
) -> None:
    """Every key point must be reachable from the start by 4-connected moves over free cells."""
    field = distance_field(grid, keypoints[start])
    for name, cell in keypoints.items():
        if field[cell] < 0:
            raise doc.error(
                f"{list(cell)} cannot be reached from {start!r} by forward / left / backward / right "
                "moves over free cells",
                node=nodes[name],
                field=join("keypoints", name),
            )
    far = max(keypoints, key=lambda name: field[keypoints[name]])
    if 2 * field[keypoints[far]] > MAX_ROUTE_CELLS:
        raise doc.error(
            f"{list(keypoints[far])} is {field[keypoints[far]]} steps from {start!r}: a tour there and back is "
            f"over the limit of {MAX_ROUTE_CELLS} cells; split the mission into smaller ones",
            node=nodes[far],
            field=join("keypoints", far),
        )


def mission_schema() -> dict[str, Any]:
    """The JSON Schema of the mission format, generated from the dataclasses the loader uses."""
    cell = {"type": "array", "prefixItems": [{"type": "integer", "minimum": 0}] * 2, "minItems": 2, "maxItems": 2}
    top = {
        "version": {"const": FORMAT_VERSION, "description": "mission format version"},
        "name": {"type": "string", "description": "the mission's name (default: the file name)"},
        "map": {
            **json_schema(MapConfig),
            "properties": {
                **json_schema(MapConfig)["properties"],
                "grid": {
                    "description": "rows of '.'/'0' (free) and '#'/'1' (blocked): a block text, a list of rows, "
                    "or the paper's 2-D array of 0 and 1",
                    "anyOf": [
                        {"type": "string"},
                        {
                            "type": "array",
                            "items": {"anyOf": [{"type": "string"}, {"type": "array", "items": {"enum": [0, 1]}}]},
                        },
                    ],
                },
                "file": {
                    "type": "string",
                    "description": "a map file in the same text format, relative to the mission",
                },
                "ros": {
                    "type": "string",
                    "description": "a ROS map_server map's YAML (with its PGM or PNG), relative to the mission, "
                    "downsampled to cells of cell_size_cm",
                },
            },
            "oneOf": [{"required": ["grid"]}, {"required": ["file"]}, {"required": ["ros"]}],
        },
        "keypoints": {
            "type": "object",
            "description": "name: [row, col] of each cell to visit",
            "additionalProperties": cell,
            "minProperties": 1,
        },
        "start": {"type": "string", "description": "the key point the robot starts from; the tour closes there"},
        "start_facing": {
            "enum": list(CLOCKWISE),
            "default": "forward",
            "description": "the map direction the robot faces at the start",
        },
        "bearings": json_schema(Bearings),
    }
    for name, cls in _SECTIONS.items():
        top[name] = json_schema(cls)
    top["tree"] = {
        "type": "string",
        "description": "a BehaviorTree.CPP v4 XML file, relative to the mission and inside its folder, whose "
        "shape replaces the default tree (btnav tree MISSION --format xml writes the default one)",
    }
    assert list(top) == _TOP_FIELDS
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://btnav.invalid/schema/mission-v1.json",
        "title": "btnav mission",
        "type": "object",
        "properties": top,
        "required": list(_REQUIRED),
        "additionalProperties": False,
    }
