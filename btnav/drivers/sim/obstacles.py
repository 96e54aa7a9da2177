"""Moving obstacles of a simulated world: people standing and walking over the floor.

A scenario obstacle is present from ``from_s``; ``to_s``, when given, ends its presence wherever it is (a
walker that reached its last cell stays there until then). A walker steps every ``step_s`` and, without
``to_s``, leaves the map one ``step_s`` after reaching its last cell. No obstacle appears in or steps into
the robot's cell, nor into a cell the robot's body reaches into: it waits there until the robot leaves,
and its later steps shift by the wait.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from btnav.formats.scenario import Obstacle
from btnav.planning.grid import Cell, Grid

INF = math.inf
#: Radius of the robot's body: a walker never steps into a cell this close to the robot's centre.
BODY_RADIUS_CM = 15.0


class _Mover:
    """The simulated state of one scenario obstacle (index -1: not on the map yet)."""

    __slots__ = ("walk", "to_s", "step_s", "index", "next_t", "waiting", "gone")

    def __init__(self, obstacle: Obstacle) -> None:
        self.walk = tuple((int(r), int(c)) for r, c in obstacle.walk)
        self.to_s = None if obstacle.to_s is None else float(obstacle.to_s)
        self.step_s = None if obstacle.step_s is None else float(obstacle.step_s)
        self.index = -1
        self.next_t = float(obstacle.from_s)
        self.waiting = False
        self.gone = False


class Crowd:
    """Every moving obstacle, and which cells are solid now (``solid[row * cols + col]``).

    ``solid`` is shared with the ultrasonic model; ``version`` grows with every change to it, so a cached
    range stays valid while it is unchanged. ``next_t`` is the time of the next obstacle event.
    """

    def __init__(self, truth: Grid, obstacles: Sequence[Obstacle]) -> None:
        self.rows, self.cols = truth.rows, truth.cols
        self.static: list[bool] = truth.blocked.ravel().tolist()
        self.solid: list[bool] = list(self.static)
        self.version = 0
        self._occ: dict[int, int] = {}
        self._movers: list[_Mover] = []
        for i, ob in enumerate(obstacles):
            if not ob.walk:
                raise ValueError(f"obstacle {i}: its walk is empty; give at least one cell")
            for c in ob.walk:
                if not truth.in_bounds((int(c[0]), int(c[1]))):
                    raise ValueError(f"obstacle {i}: cell {tuple(c)} is outside the {truth.rows} x {truth.cols} map")
            if ob.step_s is None and len(ob.walk) > 1:
                raise ValueError(f"obstacle {i}: a walk of {len(ob.walk)} cells needs step_s")
            if ob.step_s is not None and ob.step_s <= 0:
                raise ValueError(f"obstacle {i}: step_s {ob.step_s} must be positive")
            self._movers.append(_Mover(ob))
        self.n_waiting = 0
        self.next_t = INF
        self._refresh()

    @property
    def occupied(self) -> bool:
        """True when a moving obstacle stands on the map now."""
        return bool(self._occ)

    def cells(self) -> set[Cell]:
        """Cells occupied by moving obstacles now."""
        return {divmod(i, self.cols) for i in self._occ}

    def is_blocked(self, cell: Cell) -> bool:
        """True when ``cell`` is off the map, a wall, or holds a moving obstacle now."""
        r, c = cell
        return not (0 <= r < self.rows and 0 <= c < self.cols) or self.solid[r * self.cols + c]

    def fire_due(self, t: float, robot: Cell, touches: Callable[[Cell], bool]) -> None:
        """Fire every obstacle event due by ``t`` (``robot`` is the robot's cell, ``touches`` says whether
        its body reaches into a cell)."""
        for m in self._movers:
            while m.next_t <= t:
                self._fire(m, m.next_t, robot, touches)
        self._refresh()

    def retry_waiting(self, t: float, robot: Cell, touches: Callable[[Cell], bool]) -> None:
        """The robot moved: obstacles waiting for it move now (their schedule shifts by the wait)."""
        for m in self._movers:
            if m.waiting:
                self._fire(m, t, robot, touches)
        self._refresh()

    def _refresh(self) -> None:
        nxt = INF
        waiting = 0
        for m in self._movers:
            if m.next_t < nxt:
                nxt = m.next_t
            waiting += m.waiting
        self.next_t = nxt
        self.n_waiting = waiting

    def _fire(self, m: _Mover, t: float, robot: Cell, touches: Callable[[Cell], bool]) -> None:
        """One obstacle event at time ``t``: appear, step, leave, or wait for the robot to move away."""
        if m.to_s is not None and t >= m.to_s:
            self._leave(m)
            return
        if m.index + 1 < len(m.walk):
            target = m.walk[m.index + 1]
            if target == robot or touches(target):
                m.waiting = True
                m.next_t = INF if m.to_s is None else m.to_s
                return
            if m.index >= 0:
                self._vacate(m.walk[m.index])
            self._occupy(target)
            m.index += 1
            m.waiting = False
            last = m.index == len(m.walk) - 1
            nxt = INF if m.step_s is None else t + m.step_s
            if m.to_s is not None and (last or m.to_s < nxt):
                nxt = m.to_s
            m.next_t = nxt
        else:
            self._leave(m)

    def _leave(self, m: _Mover) -> None:
        if m.index >= 0 and not m.gone:
            self._vacate(m.walk[m.index])
        m.gone = True
        m.waiting = False
        m.next_t = INF

    def _occupy(self, cell: Cell) -> None:
        i = cell[0] * self.cols + cell[1]
        self._occ[i] = self._occ.get(i, 0) + 1
        self.solid[i] = True
        self.version += 1

    def _vacate(self, cell: Cell) -> None:
        i = cell[0] * self.cols + cell[1]
        left = self._occ[i] - 1
        if left:
            self._occ[i] = left
        else:
            del self._occ[i]
            self.solid[i] = self.static[i]
        self.version += 1


def touches_body(x_cm: float, y_cm: float, cell: Cell, cell_cm: float) -> bool:
    """True when a robot body (a disc of ``BODY_RADIUS_CM``) centred at (x_cm, y_cm) reaches into ``cell``:
    people do not step onto a robot, nor into the spot right in front of it."""
    nx = min(max(x_cm, cell[1] * cell_cm), (cell[1] + 1) * cell_cm)
    ny = min(max(y_cm, cell[0] * cell_cm), (cell[0] + 1) * cell_cm)
    return (nx - x_cm) ** 2 + (ny - y_cm) ** 2 < BODY_RADIUS_CM * BODY_RADIUS_CM
