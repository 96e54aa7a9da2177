"""Scenario files: the simulated world of a run (ground truth, moving obstacles, noise, faults).

The dataclasses are the single source of truth for the format, like :mod:`btnav.formats.mission`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import yaml

from btnav.formats.mission import Mission, load_grid
from btnav.formats.yamlspec import Document, build, convert, is_null, join, spec
from btnav.planning.grid import Cell, Grid


@dataclass(frozen=True)
class SimRobotConfig:
    """The simulated robot's dynamics and sensor imperfections.

    Every default is the ideal robot the simulator always was (``missions/scenarios/ideal.yaml``); the
    docs name the unit and, for the new imperfections, what a real robot gives
    (``missions/scenarios/paper-robot.yaml`` has each with its source).
    """

    # -- motors and floor ----------------------------------------------------------------------------
    turn_rate_deg_s: float = spec(
        180.0,
        doc="rotation speed in place at PWM 1.0, in deg/s (proportional to PWM)",
        exclusive_minimum=0,
        maximum=3600,
    )
    speed_cm_s: float = spec(
        100.0, doc="forward speed at PWM 1.0, in cm/s (proportional to PWM)", exclusive_minimum=0, maximum=1000
    )
    dead_band_pwm: float = spec(
        0.0,
        doc="a wheel given this PWM or less does not turn; above it the speed grows linearly to the full speed "
        "at PWM 1.0 (a DC motor's friction; small gear motors on an L298N: 0.2-0.35). Default 0: no dead band",
        minimum=0,
        maximum=0.95,
    )
    accel_cm_s2: float = spec(
        0.0,
        doc="each wheel's speed follows the command at most this fast, in cm/s^2, starting and stopping alike, "
        "so a stop from v rolls on v^2 / (2 accel). Default 0: the speed changes at once",
        minimum=0,
        maximum=100000,
    )
    encoder_slip: float = spec(
        0.0,
        doc="fraction of wheel travel lost to slip (the encoders count it, the body does not move)",
        minimum=0,
        maximum=0.5,
    )
    drive_spread: float = spec(
        0.0,
        doc="standard deviation of a random along-track factor drawn for each forward drive (the body travels "
        "1 + spread * z times the wheels' distance; the paper measured 47-51.5 cm for one 50 cm command: 0.023). "
        "Default 0: every drive alike",
        minimum=0,
        maximum=0.2,
    )
    drift_cm_per_m: float = spec(
        0.0,
        doc="sideways veer of a straight run, in cm per metre, measured over a 50 cm run as the paper did (its "
        "6-16 cm/m is 3-8 cm off the line after 47-51.5 cm at PWM 0.6); made by a left/right wheel gain "
        "mismatch, side drawn from the seed, so the compass sees the veer and the encoders the outer wheel's "
        "extra travel. Default 0: matched wheels",
        minimum=0,
        maximum=50,
    )
    turn_creep_cm: float = spec(
        0.0,
        doc="sideways slide of the robot's centre per 90 deg turned in place, in cm, to a side drawn for each "
        "turn (a caster dragging, wheels scrubbing). Default 0: turns in place stay in place",
        minimum=0,
        maximum=20,
    )
    # -- compass ---------------------------------------------------------------------------------------
    compass_noise_deg: float = spec(
        0.5, doc="standard deviation of the compass noise, in degrees, one draw per sample", minimum=0, maximum=30
    )
    compass_bias_deg: float = spec(0.0, doc="constant compass error, in degrees", minimum=-180, maximum=180)
    compass_rate_hz: float = spec(
        0.0,
        doc="the compass takes a new sample this often and holds it in between (HMC5883L at power-on: 15 Hz; "
        "btnav's HMC5883L driver: 30 Hz; QMC5883L: 50 Hz). Default 0: a fresh sample at every read",
        minimum=0,
        maximum=200,
    )
    compass_motor_deg: float = spec(
        0.0,
        doc="heading offset in degrees at motor PWM 1.0, proportional to the PWM the motors are given (the "
        "field of their current near the compass). Default 0: motors far from the compass",
        minimum=-45,
        maximum=45,
    )
    compass_field_sd_deg: float = spec(
        0.0,
        doc="standard deviation in degrees of a heading offset that varies smoothly over the floor (a seeded "
        "random field, as steel shelving and rebar make). Default 0: a uniform field",
        minimum=0,
        maximum=45,
    )
    compass_field_cells: float = spec(
        3.0,
        doc="correlation length of that field, in cells (offsets one length apart correlate by 0.61)",
        minimum=0.5,
        maximum=1000,
    )
    compass_hard_iron: tuple[float, float] = spec(
        (0.0, 0.0),
        doc="hard-iron offset (x, y) of the raw magnetometer field in LSB (what btnav calibrate compass finds)",
        minimum=-4000,
        maximum=4000,
    )
    compass_soft_iron: tuple[float, float] = spec(
        (1.0, 1.0),
        doc="soft-iron gain of the raw field's x and y axes (ratio 1.25: one axis reads 1.25 x the other)",
        exclusive_minimum=0,
        maximum=10,
    )
    # -- ultrasonic ------------------------------------------------------------------------------------
    range_noise_cm: float = spec(
        1.0, doc="standard deviation of the ultrasonic noise, in cm, one draw per ping", minimum=0, maximum=100
    )
    range_far_noise_cm_per_m: float = spec(
        0.0,
        doc="extra noise standard deviation per metre beyond 100 cm, in cm (the paper found readings beyond "
        "100 cm not accurate). Default 0: the same noise at every distance",
        minimum=0,
        maximum=100,
    )
    range_dropout: float = spec(
        0.0,
        doc="probability that a ping's echo is lost; like every ping that hears nothing it reads the sensor's "
        "longest distance (400 cm), as a real HC-SR04 through gpiozero does",
        minimum=0,
        maximum=1,
    )
    range_ping_s: float = spec(
        0.0,
        doc="seconds between pings, the sensor pinging on its own (gpiozero's DistanceSensor: 0.06; at least "
        "0.01). Default 0: a fresh ping at every read",
        minimum=0,
        maximum=1,
    )
    range_median_of: int = spec(
        1,
        doc="a reading is the median of the last this many pings (gpiozero's queue_len; btnav's HC-SR04 "
        "driver: 3). Default 1: the last ping",
        minimum=1,
        maximum=9,
    )
    range_min_cm: float = spec(
        0.0,
        doc="nothing reads closer than this, in cm (HC-SR04 datasheet: 2 cm). Default 0",
        minimum=0,
        maximum=50,
    )
    range_grazing_deg: float = spec(
        0.0,
        doc="a ray that meets a wall at less than this angle, in degrees between the ray and the wall, returns "
        "no echo (the sound glances off). Default 0: every wall echoes",
        minimum=0,
        maximum=89,
    )
    person_echo_p: float = spec(
        1.0,
        doc="probability that a ping echoes off a person (a moving obstacle); otherwise the sound passes them "
        "(clothes absorb it) and the ping reads what is behind. Default 1: people echo like walls",
        minimum=0,
        maximum=1,
    )
    # -- encoders --------------------------------------------------------------------------------------
    encoder_miss_rate: float = spec(
        0.0,
        doc="fraction of encoder edges that are not counted (a slow callback, a dirty slot). Default 0",
        minimum=0,
        maximum=0.5,
    )
    encoder_bounce_rate: float = spec(
        0.0,
        doc="fraction of encoder edges counted twice (contact bounce on a slotted disc without debounce). Default 0",
        minimum=0,
        maximum=0.5,
    )


@dataclass(frozen=True)
class Obstacle:
    """A moving obstacle: one cell (``walk`` of length 1) or a walker stepping along ``walk``.

    It appears at ``from_s``; a walker moves one cell every ``step_s`` and leaves the map after the
    last cell (or stays there until ``to_s`` when given); a fixed cell stays until ``to_s`` (or the end).
    It never steps into the robot's own cell: it waits.
    """

    walk: tuple[Cell, ...]
    from_s: float = 0.0
    to_s: float | None = None
    step_s: float | None = None


@dataclass(frozen=True)
class Fault:
    """A sensor fault from ``from_s`` to ``to_s`` (None: to the end): raise an error, read nothing, stick, or die."""

    sensor: Literal["compass", "range", "encoders"] = spec(doc="which sensor fails", required=True)
    kind: Literal["error", "none", "stuck", "dead", "kidnap"] = spec(
        doc="error: the driver raises; none: no reading; stuck: the last reading repeats; dead: unplugged "
        "from from_s on (the ultrasonic never hears an echo and reads None, the compass does not answer "
        "and raises, the encoders give no pulses); kidnap: see Kidnap",
        required=True,
    )
    from_s: float = spec(0.0, doc="start of the fault, in s", minimum=0)
    to_s: float | None = spec(
        None, doc="end of the fault, in s (omitted: to the end; a dead sensor has none)", minimum=0
    )


@dataclass(frozen=True)
class Kidnap:
    """``{kind: kidnap, at_s: T, cell: [r, c]}`` in the faults: at the first moment from ``at_s`` on when the
    robot stands still, the true robot is carried to the centre of ``cell``, facing as it did (the
    kidnapped-robot test: the encoders count nothing, the robot's belief stays where it was)."""

    kind: Literal["kidnap"] = spec(doc="kidnap", required=True)
    at_s: float = spec(doc="when, in s; the robot is carried once it stands still", required=True, minimum=0)
    cell: tuple[int, int] = spec(doc="where to: [row, col], a free cell of the world", required=True)


@dataclass(frozen=True, eq=False)
class Scenario:
    """A simulated world: ``world`` replaces the mission map as ground truth when given."""

    world: Grid | None = None
    robot: SimRobotConfig = SimRobotConfig()
    obstacles: tuple[Obstacle, ...] = ()
    faults: tuple[Fault, ...] = ()
    kidnaps: tuple[Kidnap, ...] = ()
    path: str | None = None


#: The shortest ping period the loader takes (a real HC-SR04 needs 60 ms between pings).
MIN_PING_S = 0.01

_TOP_FIELDS = ["world", "robot", "obstacles", "faults"]


def load_scenario(path: str | Path, mission: Mission) -> Scenario:
    """Read and validate a scenario for ``mission``; every problem is a MissionError with file:line."""
    doc = Document(path, "scenario", allow_empty=True)  # an empty scenario is the mission's world as it is
    entries = doc.mapping(doc.root, "")
    doc.unknown_keys(entries, _TOP_FIELDS, "")
    world = None
    if "world" in entries:
        world_node = entries["world"][1]
        doc.unknown_keys(doc.mapping(world_node, "world"), ["grid", "file"], "world")
        world, _ = load_grid(doc, world_node, "world")
        if world.shape != mission.grid.shape:
            raise doc.error(
                f"the world is {world.rows} x {world.cols} but the mission map is "
                f"{mission.grid.rows} x {mission.grid.cols}; they must be the same size",
                node=world_node,
                field="world",
            )
    truth = world or mission.grid
    if world is not None and not world.is_free(mission.start_cell):
        raise doc.error(
            f"the world has a wall on the start cell {list(mission.start_cell)}; the robot starts there",
            node=entries["world"][1],
            field="world",
        )
    robot = _robot(doc, entries["robot"][1]) if "robot" in entries else SimRobotConfig()
    obstacles = tuple(
        _obstacle(doc, node, join("obstacles", i), truth) for i, node in enumerate(_items(doc, entries, "obstacles"))
    )
    faults: list[Fault] = []
    kidnaps: list[Kidnap] = []
    for i, node in enumerate(_items(doc, entries, "faults")):
        where = join("faults", i)
        fields = doc.mapping(node, where)
        kind = fields.get("kind")
        if kind is not None and isinstance(kind[1], yaml.ScalarNode) and kind[1].value == "kidnap":
            kidnaps.append(_kidnap(doc, node, where, truth))
        else:
            faults.append(_fault(doc, node, where))
    return Scenario(
        world=world,
        robot=robot,
        obstacles=obstacles,
        faults=tuple(faults),
        kidnaps=tuple(kidnaps),
        path=str(path),
    )


def _robot(doc: Document, node: yaml.Node) -> SimRobotConfig:
    robot: SimRobotConfig = build(doc, SimRobotConfig, node, "robot")
    if 0 < robot.range_ping_s < MIN_PING_S:
        raise doc.error(
            f"{robot.range_ping_s:g} s between pings is too short; give 0 (a ping at every read) or at least "
            f"{MIN_PING_S:g} s (an HC-SR04 needs 0.06)",
            node=doc.mapping(node, "robot")["range_ping_s"][1],
            field="robot.range_ping_s",
        )
    return robot


def _fault(doc: Document, node: yaml.Node, where: str) -> Fault:
    fault: Fault = build(doc, Fault, node, where)
    fields = doc.mapping(node, where)
    if fault.to_s is not None and fault.kind == "dead":
        raise doc.error(
            "a dead sensor stays dead: drop to_s, or use kind: none for a window without readings",
            node=fields["to_s"][1],
            field=join(where, "to_s"),
        )
    if fault.to_s is not None and fault.to_s < fault.from_s:
        raise doc.error("to_s must not be before from_s", node=fields["to_s"][1], field=join(where, "to_s"))
    return fault


def _kidnap(doc: Document, node: yaml.Node, where: str, truth: Grid) -> Kidnap:
    kidnap: Kidnap = build(doc, Kidnap, node, where)
    cell_node = doc.mapping(node, where)["cell"][1]
    if not truth.in_bounds(kidnap.cell):
        raise doc.error(
            f"{list(kidnap.cell)} is outside the {truth.rows} x {truth.cols} map",
            node=cell_node,
            field=join(where, "cell"),
        )
    if not truth.is_free(kidnap.cell):
        raise doc.error(
            f"{list(kidnap.cell)} is a wall; the robot is put down on a free cell",
            node=cell_node,
            field=join(where, "cell"),
        )
    return kidnap


def _items(doc: Document, entries: dict[str, tuple[yaml.Node, yaml.Node]], key: str) -> list[yaml.Node]:
    """The list under ``key``; missing or null is none."""
    if key not in entries or is_null(entries[key][1]):
        return []
    return doc.sequence(entries[key][1], key)


def _obstacle(doc: Document, node: yaml.Node, path: str, truth: Grid) -> Obstacle:
    entries = doc.mapping(node, path)
    doc.unknown_keys(entries, ["cell", "walk", "from_s", "to_s", "step_s"], path)
    if ("cell" in entries) == ("walk" in entries):
        raise doc.error("give exactly one of 'cell: [row, col]' or 'walk: [[row, col], ...]'", node=node, field=path)

    def number(key: str, default: float | None, positive: bool = False) -> float | None:
        if key not in entries or (default is None and is_null(entries[key][1])):
            return default
        value = convert(
            doc, float, entries[key][1], join(path, key), {"exclusive_minimum": 0} if positive else {"minimum": 0}
        )
        return float(value)

    def cell(n: yaml.Node, where: str) -> Cell:
        pair = convert(doc, tuple[int, int], n, where, {})
        if not truth.in_bounds(pair):
            raise doc.error(f"{list(pair)} is outside the {truth.rows} x {truth.cols} map", node=n, field=where)
        if not truth.is_free(pair):
            raise doc.error(f"{list(pair)} is a wall; moving obstacles stand on free cells", node=n, field=where)
        return pair

    if "cell" in entries:
        walk: tuple[Cell, ...] = (cell(entries["cell"][1], join(path, "cell")),)
    else:
        items = doc.sequence(entries["walk"][1], join(path, "walk"))
        if not items:
            raise doc.error("a walk needs at least one cell", node=entries["walk"][1], field=join(path, "walk"))
        walk = tuple(cell(n, join(join(path, "walk"), i)) for i, n in enumerate(items))
        for i, (a, b) in enumerate(zip(walk, walk[1:])):
            if abs(a[0] - b[0]) + abs(a[1] - b[1]) != 1:
                raise doc.error(
                    f"{list(a)} to {list(b)} is not one step; a walker moves to a 4-neighbour each step",
                    node=items[i + 1],
                    field=join(join(path, "walk"), i + 1),
                )
    from_s = number("from_s", 0.0) or 0.0
    to_s = number("to_s", None)
    step_s = number("step_s", None, positive=True)
    if len(walk) > 1 and step_s is None:
        raise doc.error(
            "a walk of several cells needs step_s (seconds per cell)", node=node, field=join(path, "step_s")
        )
    if to_s is not None and to_s < from_s:
        raise doc.error("to_s must not be before from_s", node=entries["to_s"][1], field=join(path, "to_s"))
    return Obstacle(walk=walk, from_s=from_s, to_s=to_s, step_s=step_s)
