"""How long driving a route takes: its cells at the forward speed plus its quarter turns at the turning speed.

The robot drives cell by cell and turns in place, so a route's time is ``cells x cell / forward speed``
plus ``quarter turns x 90 deg / turning speed`` (a U-turn is two quarter turns), both speeds being the
robot's speed at PWM 1.0 times the mission's PWM. On top, every cell and every turn costs ``step_s``
(the ticks in which a step starts and is judged done) and every turn ``settle_s`` (the wait for a fresh
compass reading inside the band). Waits for obstacles, replans and recoveries come on top of that; on the
shipped missions the simulator without a scenario lands within 1 % of the estimate.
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


def quarter_turns(paths: Iterable[tuple[Cell, ...]], facing: str) -> int:
    """The quarter turns in place that driving ``paths`` one after the other takes, starting to face ``facing``."""
    turns = 0
    for path in paths:
        for a, b in zip(path, path[1:]):
            heading = direction_between(a, b)
            apart = (CLOCKWISE.index(heading) - CLOCKWISE.index(facing)) % 4
            turns += min(apart, 4 - apart)
            facing = heading
    return turns


def estimate(
    paths: Iterable[tuple[Cell, ...]],
    facing: str,
    cell_size_cm: float,
    forward_cm_s: float,
    turn_deg_s: float,
    step_s: float = 0.0,
    settle_s: float = 0.0,
) -> Estimate:
    """The time to drive ``paths`` (legs of cells, both ends included) at these speeds, from facing ``facing``."""
    legs = list(paths)
    cells = sum(len(p) - 1 for p in legs)
    turns = quarter_turns(legs, facing)
    seconds = cells * (cell_size_cm / forward_cm_s + step_s) + turns * (90.0 / turn_deg_s + step_s + settle_s)
    return Estimate(cells, turns, seconds)
