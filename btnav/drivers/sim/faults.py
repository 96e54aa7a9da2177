"""Fault windows of the simulated sensors, and the kidnaps of the simulated robot.

A sensor's faults are windows ``from_s <= t < to_s`` (no ``to_s``: to the end); the first matching
window wins. ``error``: the driver raises :class:`DriverError`. ``none``: no reading (the compass and the
rangefinder return None; the encoders get no pulses, so their ticks are lost for good). ``stuck``: the last
reading returned before the fault repeats (the first reading of the window when there was none); for the
encoders the counter keeps counting underneath and the reading jumps back after. ``dead``: unplugged from
``from_s`` on: the ultrasonic hears no echo ever (None), the compass does not answer on its bus (raises),
the encoders get no pulses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from btnav.drivers.base import DriverError
from btnav.formats.scenario import Fault, Kidnap
from btnav.planning.grid import Cell

INF = math.inf
SENSORS = ("compass", "range", "encoders")
KINDS = ("error", "none", "stuck", "dead")
PART = {"compass": "simulated compass", "range": "simulated rangefinder", "encoders": "simulated wheel encoders"}
#: What a reading returns before any reading was taken (for ``stuck``).
NEVER: Any = object()


class FaultWindows:
    """The fault windows of one sensor."""

    __slots__ = ("sensor", "faults")

    def __init__(self, sensor: str, faults: Sequence[Fault]) -> None:
        self.sensor = sensor
        self.faults = tuple(faults)

    def at(self, t: float) -> Fault | None:
        """The fault active at time ``t``, if any."""
        for f in self.faults:
            if f.from_s <= t and (f.to_s is None or t < f.to_s):
                return f
        return None

    def apply(self, t: float, value: Any, last: Any) -> tuple[Any, Any]:
        """``(reading, new last reading)`` under the fault active at ``t``: ``error`` (and a dead compass)
        raises, ``none`` and ``dead`` read nothing, ``stuck`` repeats the last reading from before it."""
        f = self.at(t) if self.faults else None
        if f is None:
            return value, value
        if f.kind == "error" or (f.kind == "dead" and self.sensor == "compass"):
            raise self.error(f, t)
        if f.kind in ("none", "dead"):
            return None, None
        held = value if last is NEVER else last
        return held, held

    def error(self, f: Fault, t: float) -> DriverError:
        """The DriverError of fault ``f`` at time ``t``, naming the part and the window."""
        if f.kind == "dead":
            return DriverError(f"{PART[self.sensor]}: no answer at t={t:.3f} s (dead from {f.from_s:g} s)")
        until = "the end" if f.to_s is None else f"{f.to_s:g} s"
        return DriverError(
            f"{PART[self.sensor]}: injected read error at t={t:.3f} s (fault from {f.from_s:g} s to {until})"
        )


def check_faults(faults: Sequence[Fault]) -> dict[str, list[Fault]]:
    """The faults by sensor; ValueError for a sensor or kind the simulator does not know."""
    out: dict[str, list[Fault]] = {name: [] for name in SENSORS}
    for i, f in enumerate(faults):
        if f.sensor not in SENSORS or f.kind not in KINDS:
            raise ValueError(f"fault {i}: sensor {f.sensor!r} / kind {f.kind!r} is not simulated")
        if f.kind == "dead" and f.to_s is not None:
            raise ValueError(f"fault {i}: a dead {f.sensor} stays dead; it has no to_s")
        out[f.sensor].append(f)
    return out


class PulseGate:
    """When the encoders get pulses: not inside a ``none`` or ``dead`` window of theirs."""

    __slots__ = ("windows", "edges", "i", "next_t")

    def __init__(self, faults: Sequence[Fault]) -> None:
        self.windows = [
            (float(f.from_s), INF if f.to_s is None else float(f.to_s)) for f in faults if f.kind in ("none", "dead")
        ]
        self.edges = sorted({t for w in self.windows for t in w if t != INF})
        self.i = 0
        self.next_t = self.edges[0] if self.edges else INF

    def counting(self, t: float) -> bool:
        """True when pulses reach the counter at time ``t``; moves ``next_t`` past ``t``."""
        edges = self.edges
        while self.i < len(edges) and edges[self.i] <= t:
            self.i += 1
        self.next_t = edges[self.i] if self.i < len(edges) else INF
        return not any(a <= t < b for a, b in self.windows)


class Kidnaps:
    """The kidnaps still to come, in time order; the next one is due from ``next_t`` on."""

    __slots__ = ("pending", "next_t")

    def __init__(self, kidnaps: Sequence[Kidnap], start_s: float = 0.0) -> None:
        """``kidnaps`` before ``start_s`` belong to the run this one resumes, and are dropped."""
        due = [(float(k.at_s), (int(k.cell[0]), int(k.cell[1]))) for k in kidnaps if k.at_s >= start_s]
        self.pending = sorted(due, reverse=True)
        self.next_t = self.pending[-1][0] if self.pending else INF

    def due(self, t: float) -> Cell | None:
        """The cell of the kidnap due at ``t`` (it stays due until :meth:`done`), or None."""
        return self.pending[-1][1] if self.pending and self.pending[-1][0] <= t else None

    def done(self) -> None:
        """The due kidnap happened."""
        self.pending.pop()
        self.next_t = self.pending[-1][0] if self.pending else INF
