"""Benchmarks of btnav.planning against its peers; prints markdown tables. Run: python -m bench.planning.

Ratios and times come from one run on this machine; nothing here asserts a time. Peers (the ``bench``
extra: python-tsp, elkai, pyastar2d, networkx, pathfinding, scipy) that are not installed are skipped and
named in the output.
"""

from __future__ import annotations

import importlib
import random
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np

from bench.tsplib import DATA_DIR, read_all
from btnav.planning import Grid, astar, distance_field, distance_matrix, solve_tour
from btnav.planning.tsp import EXACT_MAX_POINTS, tour_length

MOVINGAI_DIR = DATA_DIR / "movingai"
SEEDS = range(5)
ANNEAL_LIMIT_S = 1.0
QUERIES_PER_MAP = 10
MATRIX_POINTS = 30


def main() -> None:
    """Print every planning table."""
    missing = [
        name for name in ("python_tsp", "elkai", "pyastar2d", "networkx", "pathfinding", "scipy") if not _peer(name)
    ]
    print("# btnav.planning benchmarks\n")
    if missing:
        print(f"Peers not installed, their columns skipped: {', '.join(missing)}\n")
    if not DATA_DIR.is_dir():
        print(f"No benchmark data at {DATA_DIR}; nothing to measure.")
        return
    print(_markdown(*tour_table()))
    print(_markdown(*astar_table()))
    print(_markdown(*matrix_table()))


def tour_table() -> tuple[str, list[str], list[list[str]]]:
    """TSPLIB: length / optimum and seconds for exact, anneal (1 s limit, 5 seeds), nearest and the peers."""
    python_tsp, elkai = _peer("python_tsp"), _peer("elkai")
    header = [
        "instance",
        "n",
        "optimum",
        "exact",
        "exact s",
        "anneal median",
        "anneal worst",
        "anneal s",
        "nearest",
        "python-tsp SA",
        "python-tsp SA s",
        "python-tsp DP s",
        "elkai",
        "elkai s",
    ]
    rows = []
    for instance in read_all():
        d, opt, n = instance.dist, instance.optimum, len(instance.dist)
        row = [instance.name, str(n), str(opt)]
        if n <= EXACT_MAX_POINTS:
            tour, seconds = _timed(solve_tour, d, method="exact")
            row += [_ratio(tour.length, opt), f"{seconds:.2f}"]
        else:
            row += ["-", "-"]
        runs = [_timed(solve_tour, d, method="anneal", seed=s, time_limit_s=ANNEAL_LIMIT_S) for s in SEEDS]
        ratios = [tour.length / opt for tour, _ in runs]
        row += [
            f"{statistics.median(ratios):.4f}",
            f"{max(ratios):.4f}",
            f"{statistics.median(s for _, s in runs):.2f}",
        ]
        row.append(_ratio(solve_tour(d, method="nearest").length, opt))
        if python_tsp:
            from python_tsp.exact import solve_tsp_dynamic_programming
            from python_tsp.heuristics import solve_tsp_simulated_annealing

            random.seed(0)
            np.random.seed(0)
            (perm, length), seconds = _timed(solve_tsp_simulated_annealing, d.astype(float))
            row += [_ratio(length, opt), f"{seconds:.2f}"]
            if n <= EXACT_MAX_POINTS:
                _, seconds = _timed(solve_tsp_dynamic_programming, d.astype(float))
                row.append(f"{seconds:.2f}")
            else:
                row.append("-")
        else:
            row += ["-", "-", "-"]
        if elkai:
            order, seconds = _timed(elkai.DistanceMatrix(d.tolist()).solve_tsp)
            row += [_ratio(tour_length(d, order[:-1], closed=True), opt), f"{seconds:.2f}"]
        else:
            row += ["-", "-"]
        rows.append(row)
    title = (
        "## Tours on TSPLIB: length / optimum\n\n"
        f"anneal: {ANNEAL_LIMIT_S:g} s limit (its fixed budget usually ends sooner), seeds {SEEDS.start}-"
        f"{SEEDS.stop - 1}, median and worst ratio, median seconds. nearest: nearest neighbour, the paper's "
        '"without SA". python-tsp SA with its defaults (seed 0); python-tsp DP only timed; elkai (LKH, '
        "compiled) as the reference."
    )
    return title, header, rows


def astar_table() -> tuple[str, list[str], list[list[str]]]:
    """Moving AI maps: ms per A* query for btnav (with and without tie-break) and the peers."""
    pyastar2d, nx, pathfinding = _peer("pyastar2d"), _peer("networkx"), _peer("pathfinding")
    header = [
        "map",
        "size",
        "mean length",
        "btnav ms",
        "no tie-break ms",
        "tie-break speedup",
        "pyastar2d ms",
        "btnav / pyastar2d",
        "networkx ms",
        "networkx / btnav",
        "pathfinding ms",
        "pathfinding / btnav",
    ]
    rows = []
    maps = [(p.stem, read_movingai(p)) for p in sorted(MOVINGAI_DIR.glob("*.map"))]
    maps.append(("open512 (no obstacles)", Grid(np.zeros((512, 512), dtype=bool))))
    for name, grid in maps:
        pairs = _query_pairs(grid, QUERIES_PER_MAP, seed=len(name))
        lengths = [len(astar(grid, s, t)) - 1 for s, t in pairs]
        ours = _per_query(pairs, lengths, astar, grid)
        plain = _per_query(pairs, lengths, astar, grid, tie_break=False)
        row = [
            name,
            f"{grid.rows}x{grid.cols}",
            f"{statistics.mean(lengths):.0f}",
            _ms(ours),
            _ms(plain),
            f"{plain / ours:.1f}x",
        ]
        if pyastar2d:
            weights = np.where(grid.blocked, np.inf, 1.0).astype(np.float32)
            theirs = _per_query(pairs, lengths, pyastar2d.astar_path, weights)
            row += [_ms(theirs), f"{ours / theirs:.1f}x"]
        else:
            row += ["-", "-"]
        if nx:
            graph, build = _timed(_networkx_graph, nx, grid)
            theirs = build + _per_query(pairs, lengths, nx.astar_path, graph, heuristic=_manhattan)
            row += [_ms(theirs), f"{theirs / ours:.0f}x"]
        else:
            row += ["-", "-"]
        if pathfinding:
            theirs = _pathfinding_per_query(grid, pairs, lengths)
            row += [_ms(theirs), f"{theirs / ours:.0f}x"]
        else:
            row += ["-", "-"]
        rows.append(row)
    title = (
        f"## A* on Moving AI maps: ms per query, {QUERIES_PER_MAP} seeded reachable start/goal pairs per map\n\n"
        "btnav's time includes padding the map; pyastar2d gets its float weight array ready-made; networkx "
        "and pathfinding include one graph / grid build per query (what a changed map costs). Every peer's "
        "path length is checked against btnav's. open512 is not a Moving AI map: an empty grid, where the "
        "tie-break matters most."
    )
    return title, header, rows


def matrix_table() -> tuple[str, list[str], list[list[str]]]:
    """The 30-point distance matrix on the 512x512 maps: btnav against scipy's multi-source Dijkstra."""
    scipy = _peer("scipy")
    header = ["map", "btnav s", "scipy dijkstra s", "scipy build + dijkstra s", "scipy / btnav", "equal"]
    rows = []
    for path in sorted(MOVINGAI_DIR.glob("*.map")):
        grid = read_movingai(path)
        if grid.shape != (512, 512):
            continue
        rng = np.random.default_rng(len(path.stem))
        free = np.argwhere(~grid.blocked)
        cells = [tuple(map(int, c)) for c in free[rng.choice(len(free), MATRIX_POINTS, replace=False)]]
        ours, seconds = _timed(distance_matrix, grid, cells)
        row = [path.stem, f"{seconds:.3f}"]
        if scipy:
            from scipy.sparse.csgraph import dijkstra

            graph, build = _timed(_scipy_graph, grid)
            sources = [r * grid.cols + c for r, c in cells]
            theirs, search = _timed(dijkstra, graph, directed=False, indices=sources, unweighted=True)
            theirs = theirs[:, sources]
            same = np.array_equal(np.where(np.isinf(theirs), -1, theirs).astype(np.int64), ours)
            row += [f"{search:.3f}", f"{build + search:.3f}", f"{search / seconds:.1f}x", "yes" if same else "NO"]
        else:
            row += ["-", "-", "-", "-"]
        rows.append(row)
    title = (
        f"## Distance matrix of {MATRIX_POINTS} seeded free points on the 512x512 maps: seconds\n\n"
        "btnav: one breadth-first search per point, all advanced together with numpy. scipy: "
        "csgraph.dijkstra(unweighted=True) from the same sources; 'scipy / btnav' compares the search alone "
        "(graph build not counted), the build is shown beside it."
    )
    return title, header, rows


def read_movingai(path: Path) -> Grid:
    """A Moving AI .map as a Grid: '.', 'G' and 'S' are free, everything else blocked."""
    lines = path.read_text().splitlines()
    height = int(lines[1].split()[1])
    rows = lines[4 : 4 + height]
    raw = np.frombuffer("".join(rows).encode(), dtype=np.uint8).reshape(height, -1)
    return Grid(~np.isin(raw, np.frombuffer(b".GS", dtype=np.uint8)))


def _query_pairs(grid: Grid, count: int, seed: int) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """Seeded start/goal pairs with the goal drawn from the cells the start can reach."""
    rng = np.random.default_rng(seed)
    free = np.argwhere(~grid.blocked)
    pairs = []
    while len(pairs) < count:
        start = tuple(map(int, free[rng.integers(len(free))]))
        reachable = np.argwhere(distance_field(grid, start) > 0)
        if len(reachable):
            pairs.append((start, tuple(map(int, reachable[rng.integers(len(reachable))]))))
    return pairs


def _per_query(pairs: list, lengths: list[int], search: Callable, *args, prepare: Callable | None = None, **kwargs):
    """Mean seconds of ``search(*args, start, goal, **kwargs)`` over the pairs, each path's length checked.

    ``prepare()``, when given, runs untimed before each search.
    """
    total = 0.0
    for (start, goal), length in zip(pairs, lengths):
        if prepare:
            prepare()
        path, seconds = _timed(search, *args, start, goal, **kwargs)
        if path is None or len(path) - 1 != length:
            raise AssertionError(f"{search.__name__} from {start} to {goal} did not find the {length}-step path")
        total += seconds
    return total / len(pairs)


def _networkx_graph(nx: ModuleType, grid: Grid):
    """The 4-connected graph of the free cells."""
    graph = nx.grid_2d_graph(grid.rows, grid.cols)
    graph.remove_nodes_from(map(tuple, np.argwhere(grid.blocked).tolist()))
    return graph


def _manhattan(a: tuple[int, int], b: tuple[int, int]) -> int:
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def _pathfinding_per_query(grid: Grid, pairs: list, lengths: list[int]) -> float:
    """Seconds per query of the pathfinding package: its grid build plus its A* (4-connected)."""
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.core.grid import Grid as PathfindingGrid
    from pathfinding.finder.a_star import AStarFinder

    board, build = _timed(PathfindingGrid, matrix=(~grid.blocked).astype(int).tolist())
    finder = AStarFinder(diagonal_movement=DiagonalMovement.never)

    def search(start, goal):
        return finder.find_path(board.node(start[1], start[0]), board.node(goal[1], goal[0]), board)[0] or None

    # Resetting the grid between queries is left untimed: the build, counted once per query, covers it.
    return build + _per_query(pairs, lengths, search, prepare=board.cleanup)


def _scipy_graph(grid: Grid):
    """The free cells' 4-neighbour edges as a scipy sparse matrix over flat cell indices."""
    from scipy.sparse import coo_matrix

    index = np.arange(grid.blocked.size).reshape(grid.shape)
    free = ~grid.blocked
    across = free[:, :-1] & free[:, 1:]
    down = free[:-1, :] & free[1:, :]
    rows = np.concatenate([index[:, :-1][across], index[:-1, :][down]])
    cols = np.concatenate([index[:, 1:][across], index[1:, :][down]])
    size = grid.blocked.size
    return coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(size, size)).tocsr()


def _peer(name: str) -> ModuleType | None:
    """The peer's module, or None when it is not installed."""
    try:
        return importlib.import_module(name)
    except ImportError:
        return None


def _timed(work: Callable, *args, **kwargs):
    """``work(*args, **kwargs)`` and the seconds it took."""
    began = time.perf_counter()
    out = work(*args, **kwargs)
    return out, time.perf_counter() - began


def _ratio(length: float, optimum: int) -> str:
    return f"{length / optimum:.4f}"


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.1f}"


def _markdown(title: str, header: list[str], rows: list[list[str]]) -> str:
    """A titled markdown table."""
    lines = [title, "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
