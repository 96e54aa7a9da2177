"""How long driving a route takes: its cells at the forward speed plus its turns in place at the turning speed.

The robot drives each straight run of a leg without stopping and turns in place between runs, so a
route's time is ``cells x cell / forward speed`` plus, for each turn, its angle less the heading
tolerance (the turn stops inside the band; the drive steers out the rest) at the turning speed (a U-turn
is one turn of two quarter turns), both speeds being the robot's speed at PWM 1.0 times the mission's
PWM. On top, every run and every turn costs ``step_s`` (the ticks in which a step starts and is judged
done) and every turn ``settle_s`` (the wait for a fresh compass reading inside the band). Each key point
reached costs a full turn more: the sweep that confirms the belief where no wall was met squarely on the
way (``Relocalise``; stopped once the part swept was enough, but since only beams within 30 degrees of an
axis make fixes, most sweeps on the shipped missions turn the whole way). Waits for obstacles, replans,
recoveries, trips to fetch a fix and the short drives of an approach come on top of that; on the shipped
missions the simulator without a scenario lands within 20 % of the estimate.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from btnav.planning.grid import CLOCKWISE, Cell, direction_between


@dataclass(frozen=True)
class Estimate:
    """A route's driving time, with the cells and quarter turns it was made of."""

    cells: int
    quarter_turns: int
    seconds: float


def turns(paths: Iterable[tuple[Cell, ...]], facing: str) -> list[int]:
    """The turns in place that driving ``paths`` one after the other takes, starting to face ``facing``: each
    as its quarter turns (1, or 2 for a U-turn)."""
    out = []
    for path in paths:
        for a, b in zip(path, path[1:]):
            heading = direction_between(a, b)
            apart = (CLOCKWISE.index(heading) - CLOCKWISE.index(facing)) % 4
            if apart:
                out.append(min(apart, 4 - apart))
            facing = heading
    return out


def quarter_turns(paths: Iterable[tuple[Cell, ...]], facing: str) -> int:
    """The quarter turns in place that driving ``paths`` one after the other takes, starting to face ``facing``."""
    return sum(turns(paths, facing))


def estimate(
    paths: Iterable[tuple[Cell, ...]],
    facing: str,
    cell_size_cm: float,
    forward_cm_s: float,
    turn_deg_s: float,
    step_s: float = 0.0,
    settle_s: float = 0.0,
    tolerance_deg: float = 0.0,
) -> Estimate:
    """The time to drive ``paths`` (legs of cells, both ends included) at these speeds, from facing ``facing``."""
    legs = list(paths)
    cells = sum(len(p) - 1 for p in legs)
    made = turns(legs, facing)
    runs = sum(1 + len(turns([p], direction_between(p[0], p[1]))) for p in legs if len(p) > 1)  # straight runs
    turning = sum(max(90.0 * q - tolerance_deg, 0.0) / turn_deg_s + step_s + settle_s for q in made)
    sweeps = sum(1 for p in legs if len(p) > 1) * (360.0 / turn_deg_s + step_s + settle_s)  # a turn a key point
    seconds = cells * cell_size_cm / forward_cm_s + runs * step_s + turning + sweeps
    return Estimate(cells, sum(made), seconds)
