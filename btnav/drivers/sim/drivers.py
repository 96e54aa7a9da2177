"""The simulated driver set: the protocol parts (compass, rangefinder, encoders, motors, clock) of one
:class:`SimWorld`, each a thin view of it."""

from __future__ import annotations

from btnav.drivers.base import DriverError, DriverSet
from btnav.drivers.sim.world import TRACK_WIDTH_CM, SimWorld
from btnav.formats.mission import Mission
from btnav.formats.scenario import Scenario
from btnav.motion import STOP, Motion
from btnav.planning.grid import Cell


class SimCompass:
    """The compass of a :class:`SimWorld`; returns None under a ``none`` fault."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    def heading_deg(self) -> float | None:
        """Heading in [0, 360) through the mission's bearings; raises DriverError under an ``error`` fault."""
        return self.world.read_compass()

    def read_raw(self) -> tuple[int, int, int] | None:
        """The raw (x, y, z) field in LSB, distorted as the scenario says (see :mod:`.compass`)."""
        return self.world.read_raw()

    @property
    def offsets(self) -> tuple[float, ...]:
        """The hard-iron offsets the heading is corrected with (the mission's drivers.compass.offsets)."""
        return self.world.compass_offsets

    @property
    def scales(self) -> tuple[float, ...]:
        """The soft-iron scales the heading is corrected with (the mission's drivers.compass.scales)."""
        return self.world.compass_scales


class SimRangefinder:
    """The ultrasonic sensor of a :class:`SimWorld`."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    def range_cm(self) -> float | None:
        """Distance ahead in cm from the robot's centre (400 when nothing echoes), None for a dead sensor."""
        return self.world.read_range_cm()


class SimEncoders:
    """The wheel encoders of a :class:`SimWorld`."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    def ticks(self) -> tuple[int, int]:
        """Cumulative (left, right) ticks of wheel travel."""
        return self.world.read_ticks()


class SimMotors:
    """The motors of a :class:`SimWorld`: the command is carried out as the clock advances."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    def apply(self, motion: Motion) -> None:
        """Drive as ``motion`` says from now on."""
        self.world.set_motion(motion)

    def stop(self) -> None:
        """Cut both motors now (with acceleration the robot still rolls on)."""
        self.world.set_motion(STOP)


class SimClock:
    """The simulated clock: waiting jumps the world's physics forward, nothing sleeps."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    def now_s(self) -> float:
        """Simulated mission time in seconds."""
        return self.world.now_s()

    def wait_until(self, t_s: float) -> None:
        """Advance the world to ``t_s`` (no-op for a time already past)."""
        self.world.advance_to(t_s)


def build_sim_drivers(
    mission: Mission,
    scenario: Scenario | None = None,
    seed: int = 0,
    start_cell: Cell | None = None,
    start_facing: str | None = None,
    *,
    start_s: float = 0.0,
    track_width_cm: float = TRACK_WIDTH_CM,
    sensor_offset_cm: float = 0.0,
) -> DriverSet:
    """The simulated driver set; its ``world`` attribute is the :class:`SimWorld`, for telemetry.

    A world that cannot hold the robot where it is asked to start (a resume into a wall, say) is a
    DriverError: one line for the user, not a traceback.
    """
    try:
        world = SimWorld(
            mission,
            scenario,
            seed,
            start_cell,
            start_facing,
            start_s=start_s,
            track_width_cm=track_width_cm,
            sensor_offset_cm=sensor_offset_cm,
        )
    except ValueError as exc:
        raise DriverError(f"simulator: {exc}") from None
    return DriverSet(
        compass=SimCompass(world),
        rangefinder=SimRangefinder(world),
        encoders=SimEncoders(world),
        motors=SimMotors(world),
        clock=SimClock(world),
        world=world,
    )
