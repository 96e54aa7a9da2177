"""The occupancy grid of a mission: a 2-D bool array (True = blocked) and the paper's four moves."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

Cell = tuple[int, int]

#: The paper's four absolute map directions as (d_row, d_col).
DIRECTIONS: dict[str, Cell] = {
    "forward": (-1, 0),
    "left": (0, -1),
    "backward": (1, 0),
    "right": (0, 1),
}
#: The directions in clockwise order (compass bearings grow clockwise), for relative turns.
CLOCKWISE: tuple[str, ...] = ("forward", "right", "backward", "left")

BLOCKED_CHARS = frozenset("#1")
FREE_CHARS = frozenset(".0")
_KNOWN = np.array([ord(c) for c in BLOCKED_CHARS | FREE_CHARS], dtype=np.uint32)


def turn(direction: str, quarter_turns: int) -> str:
    """The direction after ``quarter_turns`` clockwise quarter turns (negative: anticlockwise)."""
    return CLOCKWISE[(CLOCKWISE.index(direction) + quarter_turns) % 4]


def step(cell: Cell, direction: str) -> Cell:
    """The neighbouring cell of ``cell`` in map ``direction``."""
    d_row, d_col = DIRECTIONS[direction]
    return (cell[0] + d_row, cell[1] + d_col)


def direction_between(a: Cell, b: Cell) -> str:
    """The map direction of the single step from ``a`` to the 4-neighbour ``b``."""
    delta = (b[0] - a[0], b[1] - a[1])
    for name, d in DIRECTIONS.items():
        if d == delta:
            return name
    raise ValueError(f"{a} and {b} are not 4-neighbours")


class GridSyntaxError(ValueError):
    """A grid text is malformed; ``row`` and ``col`` (0-based) say where, when known."""

    def __init__(self, message: str, row: int | None = None, col: int | None = None) -> None:
        super().__init__(message)
        self.row = row
        self.col = col


def parse_rows(rows: list[str], max_cells: int | None = None) -> np.ndarray:
    """Parse grid rows of '#'/'1' (blocked) and '.'/'0' (free) into a bool array.

    Rows are stripped of surrounding whitespace; blank rows at either end are dropped. The size
    limit is checked before any array is allocated.
    """
    lines = [r.strip() for r in rows]
    while lines and not lines[0]:
        lines.pop(0)
    while lines and not lines[-1]:
        lines.pop()
    if not lines:
        raise GridSyntaxError("the grid is empty; give at least one row of '.' (free) and '#' (blocked)")
    width = len(lines[0])
    for i, line in enumerate(lines):
        if len(line) != width:
            raise GridSyntaxError(
                f"row {i} has {len(line)} cells but row 0 has {width}; every row must be as wide",
                i,
                min(len(line), width),
            )
    if max_cells is not None and width * len(lines) > max_cells:
        raise GridSyntaxError(
            f"the grid has {len(lines)} x {width} = {len(lines) * width} cells, over the limit of {max_cells}"
        )
    text = "".join(lines)
    raw = np.frombuffer(text.encode("utf-32-le"), dtype=np.uint32).reshape(len(lines), width)
    bad = ~np.isin(raw, _KNOWN)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise GridSyntaxError(
            f"unknown cell {lines[i][j]!r} at row {i}, col {j}; use '.' or '0' for free, '#' or '1' for blocked", i, j
        )
    return (raw == ord("#")) | (raw == ord("1"))


@dataclass(frozen=True, eq=False)
class Grid:
    """A 2-D occupancy grid; ``blocked[r, c]`` is True for a static obstacle."""

    blocked: np.ndarray

    def __post_init__(self) -> None:
        arr = np.ascontiguousarray(self.blocked, dtype=bool)
        if arr.ndim != 2 or arr.size == 0:
            raise ValueError("a grid is a non-empty 2-D array")
        arr.setflags(write=False)
        object.__setattr__(self, "blocked", arr)

    @classmethod
    def from_rows(cls, rows: list[str]) -> Grid:
        """A grid from text rows (see :func:`parse_rows`)."""
        return cls(parse_rows(rows))

    @property
    def rows(self) -> int:
        return int(self.blocked.shape[0])

    @property
    def cols(self) -> int:
        return int(self.blocked.shape[1])

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    @property
    def free_cells(self) -> int:
        return int(self.blocked.size - np.count_nonzero(self.blocked))

    def in_bounds(self, cell: Cell) -> bool:
        return 0 <= cell[0] < self.rows and 0 <= cell[1] < self.cols

    def is_free(self, cell: Cell) -> bool:
        """True when ``cell`` is on the map and not a static obstacle."""
        return self.in_bounds(cell) and not self.blocked[cell[0], cell[1]]

    def neighbours(self, cell: Cell) -> Iterator[Cell]:
        """The free 4-neighbours of ``cell``, in the order forward, left, backward, right."""
        for d_row, d_col in DIRECTIONS.values():
            n = (cell[0] + d_row, cell[1] + d_col)
            if self.is_free(n):
                yield n

    def with_obstacles(self, cells: Iterable[Cell]) -> Grid:
        """A copy with ``cells`` also blocked (cells off the map are ignored), for obstacles seen at run time.

        ``cells`` may be any iterable of cells, such as a dict of blocked cell -> expiry time.
        """
        blocked = self.blocked.copy()
        for r, c in cells:
            if 0 <= r < self.rows and 0 <= c < self.cols:
                blocked[r, c] = True
        return Grid(blocked)

    def to_rows(self) -> list[str]:
        """The grid as text rows of '.' and '#'."""
        text = np.where(self.blocked, ord("#"), ord(".")).astype(np.uint8)
        return [row.tobytes().decode("ascii") for row in text]
