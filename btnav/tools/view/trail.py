"""The path driven: the cells the robot believed it entered, and on the simulator where it truly went."""

from __future__ import annotations

from btnav.tools.view.capture import Pose

Cell = tuple[int, int]

#: A true position is kept when the robot has moved this many cells (Manhattan) since the last one kept:
#: a 30-minute run stays a few thousand points, which the page draws and the stream sends at ease.
TRUE_STEP_CELLS = 0.2


class Trail:
    """Grows by one :meth:`add` per tick on the loop's thread; readers take prefixes (``cells[:n]``)."""

    def __init__(self) -> None:
        self.cells: list[Cell] = []
        self.true: list[tuple[float, float]] = []

    def add(self, cell: Cell, true_pose: Pose | None) -> None:
        cells = self.cells
        if not cells or cells[-1] != cell:
            cells.append(cell)
        if true_pose is None:
            return
        row, col = true_pose[0], true_pose[1]
        true = self.true
        if not true or abs(row - true[-1][0]) + abs(col - true[-1][1]) >= TRUE_STEP_CELLS:
            true.append((round(row, 3), round(col, 3)))
