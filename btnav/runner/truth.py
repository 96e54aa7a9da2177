"""The simulator's ground truth judged against the robot's belief: did it really visit what it says?

Pure: positions are ``(row, col)`` in cell units, cell (r, c) centred at (r, c) (``row = y_cm / cell_cm
- 0.5``), so a position is inside cell (r, c) when it is within half a cell of (r, c) on both axes. The
runner calls :meth:`TruthJudge.observe` once per tick with the believed and the true position (as the
tick sensed it, before its command is acted on); a key point counts as truly visited only if the true
position was inside its cell on the tick the visit was marked, and a run truly succeeds only when every
key point was truly visited and the robot truly ends home. :meth:`TruthJudge.verdict` turns the believed
status and reason into the true ones.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from btnav.formats.mission import Mission
from btnav.planning.grid import Cell

Position = tuple[float, float]


def cell_of(rc: Position) -> Cell:
    """The cell a position in cell units is in (cell (r, c) spans r - 0.5 <= row < r + 0.5)."""
    return (math.floor(rc[0] + 0.5), math.floor(rc[1] + 0.5))


@dataclass
class Truth:
    """What really happened, as ``btnav run --json`` shows it under ``truth`` (:meth:`as_json`).

    ``visited``: the key points truly visited, in visit order; ``missed``: those marked visited while the
    robot truly stood elsewhere, with ``missed_by_cm`` how far its true position was from the key point's
    centre; ``wrong_cell_arrivals`` of ``arrivals``: ticks on which the believed cell changed while the
    true position was outside it; ``max_error_cm`` / ``mean_error_cm``: distance between believed and true
    position over the ticks; ``final_cell``: the cell the robot truly ends in, ``ends_home`` whether that
    is home; ``believed`` and ``total``: visits the robot believes it made, and the mission's visits.
    """

    visited: list[str] = field(default_factory=list)
    missed: list[str] = field(default_factory=list)
    missed_by_cm: list[float] = field(default_factory=list)
    wrong_cell_arrivals: int = 0
    arrivals: int = 0
    max_error_cm: float = 0.0
    mean_error_cm: float = 0.0
    final_cell: list[int] = field(default_factory=list)
    ends_home: bool = False
    believed: int = 0
    total: int = 0

    @property
    def ok(self) -> bool:
        """True when every key point was truly visited and the robot truly ends home."""
        return not self.missed and self.ends_home and len(self.visited) == self.total

    def summary(self) -> str:
        """One line: believed and true visits, what was missed and by how much, where the robot ends."""
        text = f"believed {self.believed} of {self.total}, truly {len(self.visited)}"
        parts = [f"{name}, {cm:.0f} cm off" for name, cm in zip(self.missed, self.missed_by_cm)]
        if parts:
            text += ": missed " + "; ".join(parts)
        if not self.ends_home and self.final_cell:
            text += f"{';' if parts else ':'} ends in {tuple(self.final_cell)}, not home"
        return text

    def as_json(self) -> dict[str, Any]:
        """The ``truth`` object of the JSON report."""
        return {
            "visited": list(self.visited),
            "missed": list(self.missed),
            "wrong_cell_arrivals": self.wrong_cell_arrivals,
            "max_error_cm": round(self.max_error_cm, 2),
            "mean_error_cm": round(self.mean_error_cm, 2),
            "final_cell": list(self.final_cell),
        }


class TruthJudge:
    """Watches belief and truth tick by tick (``resumed``: visits made before a resume, taken as true)."""

    def __init__(self, mission: Mission, *, resumed: Sequence[str] = ()) -> None:
        self._cell_cm = float(mission.cell_size_cm)
        self._keypoints = {name: (int(c[0]), int(c[1])) for name, c in mission.keypoints.items()}
        self._home = self._keypoints[mission.start]
        self._truth = Truth(visited=list(resumed), believed=len(resumed), total=len(self._keypoints))
        self._last_cell: Cell | None = None
        self._true: Position | None = None
        self._error_sum = 0.0
        self._ticks = 0

    def observe(
        self, believed_rc: Position, true_rc: Position, believed_cell: Cell, newly_visited: Sequence[str]
    ) -> None:
        """One tick: the believed and true positions, the believed cell and the key points marked visited."""
        t = self._truth
        cs = self._cell_cm
        error = math.hypot(believed_rc[0] - true_rc[0], believed_rc[1] - true_rc[1]) * cs
        self._error_sum += error
        self._ticks += 1
        if error > t.max_error_cm:
            t.max_error_cm = error
        cell = (int(believed_cell[0]), int(believed_cell[1]))
        if self._last_cell is not None and cell != self._last_cell:
            t.arrivals += 1
            if cell_of(true_rc) != cell:
                t.wrong_cell_arrivals += 1
        self._last_cell = cell
        true_cell = cell_of(true_rc)
        for name in newly_visited:
            t.believed += 1
            kp = self._keypoints.get(name)
            if kp is not None and true_cell == kp:
                t.visited.append(name)
            else:
                t.missed.append(name)
                target = kp if kp is not None else cell
                t.missed_by_cm.append(math.hypot(true_rc[0] - target[0], true_rc[1] - target[1]) * cs)
        self._true = true_rc

    def truth(self) -> Truth:
        """What really happened so far."""
        t = self._truth
        t.mean_error_cm = self._error_sum / self._ticks if self._ticks else 0.0
        if self._true is not None:
            final = cell_of(self._true)
            t.final_cell = [final[0], final[1]]
            t.ends_home = final == self._home
        return t

    def verdict(self, status: str, reason: str) -> tuple[str, str]:
        """The true status and reason: a believed success that truth does not bear out is a failure."""
        truth = self.truth()
        if status == "success" and not truth.ok:
            return "failure", truth.summary()
        return status, reason
