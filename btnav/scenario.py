"""Scenario files: the simulated world of a run (ground truth, moving obstacles, noise, faults).

The dataclasses are the single source of truth for the format, like :mod:`btnav.mission`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from btnav.planning.grid import Cell, Grid
from btnav.yamlspec import spec


@dataclass(frozen=True)
class SimRobotConfig:
    """The simulated robot's dynamics and sensor imperfections."""

    turn_rate_deg_s: float = spec(180.0, doc="rotation speed at PWM 1.0 (proportional to PWM)", exclusive_minimum=0)
    speed_cm_s: float = spec(100.0, doc="forward speed at PWM 1.0 (proportional to PWM)", exclusive_minimum=0)
    compass_noise_deg: float = spec(0.5, doc="standard deviation of the compass noise", minimum=0)
    compass_bias_deg: float = spec(0.0, doc="constant compass error", minimum=-180, maximum=180)
    range_noise_cm: float = spec(1.0, doc="standard deviation of the ultrasonic noise", minimum=0)
    range_dropout: float = spec(0.0, doc="probability that a ping gets no echo", minimum=0, maximum=1)
    encoder_slip: float = spec(0.0, doc="fraction of wheel travel lost to slip", minimum=0, exclusive_maximum=1)
    drift_cm_per_m: float = spec(
        0.0, doc="sideways veer per metre driven (paper: 6-16 cm/m at PWM 0.6)", minimum=0, maximum=50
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
    """A sensor fault from ``from_s`` to ``to_s`` (None: to the end): raise an error, read nothing, or stick."""

    sensor: Literal["compass", "range", "encoders"] = spec(doc="which sensor fails", required=True)
    kind: Literal["error", "none", "stuck"] = spec(
        doc="error: the driver raises; none: no reading; stuck: the last reading repeats", required=True
    )
    from_s: float = spec(0.0, doc="start of the fault", minimum=0)
    to_s: float | None = spec(None, doc="end of the fault (omitted: to the end)", minimum=0)


@dataclass(frozen=True, eq=False)
class Scenario:
    """A simulated world: ``world`` replaces the mission map as ground truth when given."""

    world: Grid | None = None
    robot: SimRobotConfig = SimRobotConfig()
    obstacles: tuple[Obstacle, ...] = ()
    faults: tuple[Fault, ...] = ()
    path: str | None = None
