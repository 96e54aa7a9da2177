"""Mission files: YAML -> :class:`Mission` (frozen dataclasses), every error with file:line and field.

The dataclasses below are the single source of truth for the format: the loader validates against
their fields' metadata and ``btnav schema`` generates the JSON Schema from the same metadata.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from btnav.planning.grid import Cell, Grid


def spec(default: object = None, *, doc: str, required: bool = False, **constraints: object) -> object:
    """A dataclass field with its documentation and constraints (minimum, exclusive_minimum, ...)."""
    meta = {"doc": doc, "required": required, **constraints}
    if required:
        return field(metadata=meta)
    if isinstance(default, (list, dict, tuple)) and not isinstance(default, tuple):
        return field(default_factory=lambda: default, metadata=meta)
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class Bearings:
    """Compass bearings measured on site for the map's four directions (need not be 90° apart)."""

    forward: float = spec(doc="bearing when facing map-forward (row - 1)", required=True, minimum=0, exclusive_maximum=360)
    right: float = spec(doc="bearing when facing map-right (col + 1)", required=True, minimum=0, exclusive_maximum=360)
    backward: float = spec(doc="bearing when facing map-backward (row + 1)", required=True, minimum=0, exclusive_maximum=360)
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

    heading_tolerance_deg: float = spec(2.0, doc="aligned when the compass is within this of the bearing", exclusive_minimum=0, maximum=45)
    obstacle_range_cm: float = spec(100.0, doc="ultrasonic readings at or beyond this are not trusted (clear)", exclusive_minimum=0)
    obstacle_wait_s: float = spec(5.0, doc="wait this long for a moving obstacle before trying right / left / back", minimum=0)
    stop_margin_cm: float = spec(15.0, doc="blocked = reading < distance still to drive in this cell + margin", minimum=0)
    forward_pwm: float = spec(0.6, doc="PWM duty cycle when driving forward", exclusive_minimum=0, maximum=1)
    turn_pwm: float = spec(0.3, doc="PWM duty cycle when turning in place", exclusive_minimum=0, maximum=1)
    compass_timeout_s: float = spec(2.0, doc="heading unreadable this long: the step fails", minimum=0)
    blocked_ttl_s: float = spec(60.0, doc="a cell seen blocked at run time is avoided this long", minimum=0)
    mission_timeout_s: float = spec(1800.0, doc="the mission fails when it has not finished by then", exclusive_minimum=0)


@dataclass(frozen=True)
class RobotConfig:
    """Wheel and encoder geometry: how many encoder ticks one cell takes."""

    wheel_circumference_cm: float = spec(20.4, doc="circumference of the encoder wheels", exclusive_minimum=0)
    encoder_counts_per_rev: int = spec(20, doc="slots (or counts) per wheel revolution", exclusive_minimum=0)
    edges: Literal["rising", "both"] = spec("rising", doc="count rising edges only, or both edges (twice the ticks)")


@dataclass(frozen=True)
class CompassWiring:
    """The I2C compass."""

    chip: Literal["auto", "hmc5883l", "qmc5883l"] = spec("auto", doc="compass chip; auto probes 0x1E then 0x0D")
    bus: int = spec(1, doc="I2C bus number (/dev/i2c-N)", minimum=0)
    address: int | None = spec(None, doc="7-bit I2C address (default 0x1E for HMC5883L, 0x0D for QMC5883L)", minimum=0, maximum=127)
    declination_deg: float = spec(0.0, doc="magnetic declination added to the heading", minimum=-180, maximum=180)
    offsets: tuple[float, float] = spec((0.0, 0.0), doc="hard-iron offsets (x, y), from btnav calibrate compass")
    scales: tuple[float, float] = spec((1.0, 1.0), doc="soft-iron scales (x, y), from btnav calibrate compass", exclusive_minimum=0)


@dataclass(frozen=True)
class RangefinderWiring:
    """The HC-SR04 ultrasonic sensor (BCM pin numbers)."""

    trigger: int = spec(23, doc="BCM pin of TRIG", minimum=0, maximum=53)
    echo: int = spec(24, doc="BCM pin of ECHO (through a 5 V -> 3.3 V divider)", minimum=0, maximum=53)
    max_distance_m: float = spec(4.0, doc="longest distance reported", exclusive_minimum=0, maximum=4)
    queue_len: int = spec(3, doc="readings in the median filter (gpiozero's default 9 is too slow)", minimum=1, maximum=30)


@dataclass(frozen=True)
class EncoderWiring:
    """The wheel encoders (BCM pin numbers)."""

    left: int = spec(17, doc="BCM pin of the left encoder (channel A)", minimum=0, maximum=53)
    right: int = spec(27, doc="BCM pin of the right encoder (channel A)", minimum=0, maximum=53)
    left_b: int | None = spec(None, doc="channel B of the left encoder, for quadrature", minimum=0, maximum=53)
    right_b: int | None = spec(None, doc="channel B of the right encoder, for quadrature", minimum=0, maximum=53)


@dataclass(frozen=True)
class MotorWiring:
    """The two DC motors through an H-bridge (BCM pin numbers)."""

    left: tuple[int, int] = spec((5, 6), doc="left motor [forward pin, backward pin]", minimum=0, maximum=53)
    right: tuple[int, int] = spec((13, 19), doc="right motor [forward pin, backward pin]", minimum=0, maximum=53)
    enable: tuple[int, int] | None = spec(None, doc="[left, right] enable pins, when the bridge has them", minimum=0, maximum=53)


@dataclass(frozen=True)
class DriversConfig:
    """The Pi wiring, used with --driver pi; the simulator needs none of it."""

    compass: CompassWiring = spec(CompassWiring(), doc="the I2C compass")
    rangefinder: RangefinderWiring = spec(RangefinderWiring(), doc="the ultrasonic sensor")
    encoders: EncoderWiring = spec(EncoderWiring(), doc="the wheel encoders")
    motors: MotorWiring = spec(MotorWiring(), doc="the motors")


@dataclass(frozen=True, eq=False)
class Mission:
    """A validated mission: the map, the key points, the start and everything needed to drive it."""

    name: str
    grid: Grid
    cell_size_cm: float
    keypoints: dict[str, Cell]
    start: str
    start_facing: str
    bearings: Bearings
    planner: PlannerConfig = PlannerConfig()
    behaviour: BehaviourConfig = BehaviourConfig()
    robot: RobotConfig = RobotConfig()
    drivers: DriversConfig = DriversConfig()
    path: str | None = None
    digest: str = ""

    @property
    def start_cell(self) -> Cell:
        return self.keypoints[self.start]

    @property
    def ticks_per_cell(self) -> float:
        """Encoder ticks in one cell: cell size / circumference x counts per revolution (x2 on both edges)."""
        per_rev = self.robot.encoder_counts_per_rev * (2 if self.robot.edges == "both" else 1)
        return self.cell_size_cm / self.robot.wheel_circumference_cm * per_rev
