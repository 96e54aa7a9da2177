"""What a driver is: small Protocols for each part, the bundle a runner drives, and the error type.

Drivers never import py_trees or behaviours; the runner is the only code that calls them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from btnav.errors import DriverError
from btnav.motion import Motion

__all__ = ["Clock", "Compass", "DriverError", "DriverSet", "Motors", "Rangefinder", "WheelEncoders"]


@runtime_checkable
class Compass(Protocol):
    def heading_deg(self) -> float | None:
        """Heading in [0, 360), clockwise from north; None or DriverError when unreadable."""
        ...


@runtime_checkable
class Rangefinder(Protocol):
    def range_cm(self) -> float | None:
        """Distance to the nearest thing ahead in cm, None when there is no echo; never blocks."""
        ...


@runtime_checkable
class WheelEncoders(Protocol):
    def ticks(self) -> tuple[int, int]:
        """Cumulative (left, right) encoder ticks since start."""
        ...


@runtime_checkable
class Motors(Protocol):
    def apply(self, motion: Motion) -> None:
        """Drive the wheels as ``motion`` says until the next command."""
        ...

    def stop(self) -> None:
        """Stop both wheels now. Must be safe to call at any time, from any thread, repeatedly."""
        ...


@runtime_checkable
class Clock(Protocol):
    def now_s(self) -> float:
        """Monotonic mission time in seconds."""
        ...

    def wait_until(self, t_s: float) -> None:
        """Return at (or, for a simulated clock, jump to) time ``t_s``."""
        ...


@dataclass
class DriverSet:
    """The four parts and the clock a runner drives, plus what to call when the run is over."""

    compass: Compass
    rangefinder: Rangefinder
    encoders: WheelEncoders
    motors: Motors
    clock: Clock
    closers: list[Callable[[], None]] = field(default_factory=list)
    world: Any = None  # the simulator's ground truth (pose, collisions) for the trace; None on hardware

    def close(self) -> None:
        """Stop the motors, then release every part (each closer runs even if another fails)."""
        errors: list[BaseException] = []
        for fn in [self.motors.stop, *self.closers]:
            try:
                fn()
            except Exception as exc:  # noqa: BLE001 - every part must get its chance to close
                errors.append(exc)
        if errors:
            raise DriverError(f"closing the drivers failed: {errors[0]}") from errors[0]
