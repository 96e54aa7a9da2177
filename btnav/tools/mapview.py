"""A mission's map as text or as a picture: walls, key points (visited or not), the planned route, the
path driven and, for a simulated run, the true path beside the believed one."""

from __future__ import annotations

import io
import string
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from btnav.errors import BtnavError
from btnav.formats.mission import Mission
from btnav.planning.grid import Cell

SYMBOLS = string.ascii_uppercase + string.ascii_lowercase + string.digits
#: Characters the text map draws with, so never a key point's symbol.
MARKS = {"#": "wall", ".": "floor", "*": "route", "o": "driven", "@": "robot"}
MATPLOTLIB_HINT = "pictures need matplotlib: pip install 'btnav[plot]' (or pip install matplotlib)"
#: The picture's longer side stays under this many pixels of map, however big the map (a 2000 x 2000
#: map gets 1.2 px a cell): memory and time stay bounded.
MAX_MAP_PX = 2400
#: A cell is drawn at most this big, so that small maps are not blown up.
MAX_CELL_PX = 44
DPI = 100


@dataclass(frozen=True)
class Drive:
    """What a trace adds to a map: the cells driven, the true positions (simulator), what was visited."""

    cells: Sequence[Cell] = ()
    true_path: Sequence[tuple[float, float]] = ()
    visited: Sequence[str] | None = None  # None: no run to tell visited from pending
    status: str | None = None


def drive_of(ticks: Iterable[dict[str, Any]], report: dict[str, Any] | None) -> Drive:
    """The drive a trace recorded: its tick records (``cell``, ``true_pose``) and its end report."""
    cells: list[Cell] = []
    true_path: list[tuple[float, float]] = []
    for record in ticks:
        cell = (int(record["cell"][0]), int(record["cell"][1]))
        if not cells or cells[-1] != cell:
            cells.append(cell)
        pose = record.get("true_pose")
        if pose is not None:
            point = (float(pose[0]), float(pose[1]))
            if not true_path or abs(point[0] - true_path[-1][0]) + abs(point[1] - true_path[-1][1]) >= 0.05:
                true_path.append(point)
    if report is None:
        return Drive(cells, true_path)
    return Drive(cells, true_path, list(report.get("visited", [])), report.get("status"))


def keypoint_symbols(mission: Mission) -> dict[str, str]:
    """One character a key point: its name's first character when no other key point starts with it and
    the map does not draw with it, else the first free letter or digit."""
    names = list(mission.keypoints)
    firsts = [n[:1] for n in names]
    symbols: dict[str, str] = {}
    for name, first in zip(names, firsts):
        if first and first not in MARKS and firsts.count(first) == 1:
            symbols[name] = first
    free = (s for s in SYMBOLS if s not in symbols.values() and s not in MARKS)
    for name in names:
        if name not in symbols:
            symbols[name] = next(free, "?")
    return {name: symbols[name] for name in names}


def text_map(
    mission: Mission, route: Sequence[Cell] = (), driven: Sequence[Cell] = (), robot: Cell | None = None
) -> str:
    """The grid ('#' wall, '.' floor), the route ('*'), the path driven ('o'), key points, the robot ('@'),
    and a legend of what is drawn."""
    rows = [list(r) for r in mission.grid.to_rows()]
    for mark, cells in (("*", route), ("o", driven)):
        for r, c in cells:
            rows[r][c] = mark
    symbols = keypoint_symbols(mission)
    for name, (r, c) in mission.keypoints.items():
        rows[r][c] = symbols[name]
    if robot is not None:
        rows[robot[0]][robot[1]] = "@"
    shown = {"#", "."} | ({"*"} if route else set()) | ({"o"} if driven else set()) | ({"@"} if robot else set())
    marks = "  ".join(f"{m} {what}" for m, what in MARKS.items() if m in shown)
    points = ", ".join(f"{s} {n}" for n, s in symbols.items())
    return "\n".join("".join(r) for r in rows) + f"\n{marks}\nkey points: {points}\n"


def cell_px(mission: Mission) -> float:
    """Pixels a cell in the picture: big for small maps, shrinking so the map stays within MAX_MAP_PX."""
    return min(MAX_CELL_PX, MAX_MAP_PX / max(mission.grid.rows, mission.grid.cols))


def picture(mission: Mission, fmt: str, route: Sequence[Cell] = (), drive: Drive | None = None) -> bytes | str:
    """PNG (bytes) or SVG (text): walls as filled squares, row and column axes, key points, the route
    dashed, the path driven and its end, the true path, and a legend beside the map (never over it)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.colors import ListedColormap
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch
        from matplotlib.ticker import MaxNLocator
    except ImportError:
        raise BtnavError(MATPLOTLIB_HINT) from None
    drive = drive or Drive()
    grid = mission.grid
    px = cell_px(mission)
    scale = max(0.6, min(1.0, px / 20))  # lines and markers shrink with the cells, to a readable minimum
    width_in, height_in = grid.cols * px / DPI, grid.rows * px / DPI
    fig, ax = plt.subplots(figsize=(width_in + 3.2, height_in + 1.2), dpi=DPI)
    ax.imshow(
        grid.blocked,
        cmap=ListedColormap(["#ffffff", "#495057"]),
        vmin=0,
        vmax=1,
        interpolation="nearest",
        extent=(-0.5, grid.cols - 0.5, grid.rows - 0.5, -0.5),
    )
    if px >= 10:  # cell borders where they can be seen
        ax.set_xticks([c - 0.5 for c in range(grid.cols + 1)], minor=True)
        ax.set_yticks([r - 0.5 for r in range(grid.rows + 1)], minor=True)
        ax.grid(which="minor", color="#dee2e6", lw=0.5)
        ax.tick_params(which="minor", length=0)
    handles: list[Any] = [
        Patch(facecolor="#495057", label="wall"),
        Patch(facecolor="#ffffff", edgecolor="#adb5bd", label="floor"),
    ]
    if route:
        ax.plot([c for _, c in route], [r for r, _ in route], "--", color="#f08c00", lw=2 * scale, zorder=2)
        handles.append(Line2D([], [], ls="--", color="#f08c00", lw=2, label="planned route"))
    if drive.true_path:
        tr = drive.true_path
        ax.plot([c for _, c in tr], [r for r, _ in tr], "-", color="#ae3ec9", lw=1.2 * scale, zorder=3)
        handles.append(Line2D([], [], color="#ae3ec9", lw=1.2, label="true path (simulator)"))
    if drive.cells:
        cells = drive.cells
        ax.plot([c for _, c in cells], [r for r, _ in cells], "-", color="#0ca678", lw=2.6 * scale, zorder=3)
        handles.append(Line2D([], [], color="#0ca678", lw=2.6, label="path driven (believed)"))
        end = cells[-1]
        ring: dict[str, Any] = {"ls": "", "marker": "o", "mfc": "none", "mec": "#e03131", "mew": 2.2}
        ax.plot([end[1]], [end[0]], ms=22 * scale, zorder=6, **ring)
        label = f"end ({drive.status})" if drive.status else "end"
        handles.append(Line2D([], [], ms=12, label=f"{label} at {tuple(end)}", **ring))
    visited = set(drive.visited) if drive.visited is not None else None
    size = (11 * scale) ** 2
    for name, (r, c) in mission.keypoints.items():
        if visited is None:
            face, edge = "#1c7ed6", "white"
        elif name in visited:
            face, edge = "#2f9e44", "white"
        else:
            face, edge = "white", "#1c7ed6"
        ax.scatter([c], [r], s=size, c=face, edgecolors=edge, linewidths=1.6, zorder=5)
        if len(mission.keypoints) <= 100 or px >= 6:
            ax.annotate(
                name + (" (start)" if name == mission.start else ""),
                (c, r),
                textcoords="offset points",
                xytext=(7 * scale, 7 * scale),
                fontsize=max(6.0, 9 * scale),
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
                zorder=7,
                annotation_clip=False,
            )
    marker: dict[str, Any] = {"ls": "", "marker": "o", "ms": 9}
    if visited is None:
        handles.append(Line2D([], [], color="#1c7ed6", mec="white", label="key point", **marker))
    else:
        handles.append(Line2D([], [], color="#2f9e44", mec="white", label="key point, visited", **marker))
        handles.append(Line2D([], [], color="white", mec="#1c7ed6", mew=1.6, label="key point, not visited", **marker))
    ax.xaxis.tick_top()
    ax.xaxis.set_label_position("top")
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlim(-0.5, grid.cols - 0.5)
    ax.set_ylim(grid.rows - 0.5, -0.5)
    title = mission.name if drive.status is None else f"{mission.name}: {drive.status}"
    ax.set_title(title, fontsize=11, pad=6)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0, fontsize=8, frameon=False)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, bbox_inches="tight", dpi=DPI)
    plt.close(fig)
    data = buf.getvalue()
    return data.decode() if fmt == "svg" else data
