"""Soak: many random missions driven on the simulated robot of a profile, in-process; truth, crashes, collisions.

Run: .venv/bin/python -m bench.soak [--profile paper-robot] [--count 1000] [--seed 0] [--jobs 2]

Every case is generated from ``(seed, index)`` alone, written as YAML to a temporary folder and read back
through ``load_mission`` / ``load_scenario``, so a case reproduces on its own:

    .venv/bin/python -m bench.soak --seed 0 --only 17 --dump /tmp/case17
    btnav run /tmp/case17/mission.yaml --scenario /tmp/case17/scenario.yaml --seed SIM_SEED --json

A case: a 5x5 to 40x40 grid of varied obstacle density, 2-12 key points on free cells that a BFS reaches
from the start, bearings that grow clockwise but are not 90 degrees apart, a random start facing; a
scenario with the robot of the profile (``--profile``: a file of missions/scenarios/ by name, or a path;
only its ``robot:`` is used, drift and all), 0-4 moving obstacles (fixed cells with from/to, walkers
along free 4-connected paths), sometimes a fault window, sometimes a ground-truth world with an extra wall
(harmless, or one that walls a key point in). Each run has a mission time limit of 5 s per planned cell
+ 120 s, so a blocked run ends. Every run is judged by the simulator's truth (``btnav.runner.truth``): a
run the robot believes a success while it missed a key point or does not truly end home is a false
success. ``--profile`` may be given several times; the report has a table across them, then each one's
details. ``--shipped`` runs the shipped missions (missions/*.yaml) instead, for ``--seeds`` seeds each, on
every profile. Prints markdown; nothing here is asserted.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import random
import re
import signal
import statistics
import sys
import tempfile
import time
import traceback
from collections import Counter, defaultdict, deque
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

Cell = tuple[int, int]
STEPS: tuple[Cell, ...] = ((-1, 0), (0, -1), (1, 0), (0, 1))
FACINGS = ("forward", "right", "backward", "left")
PROFILES = Path(__file__).resolve().parent.parent / "missions" / "scenarios"
NAMES = ["dock", "shelf", "aisle", "desk", "lab", "bay", "café", "kiosk", "door", "stairs", "lift", "wc"]

#: Mission time limit per planned cell, plus a constant (the issue's suggestion).
SECONDS_PER_CELL = 5.0
SECONDS_EXTRA = 120.0


class CaseHang(Exception):
    """A case ran past its wall-clock limit."""


# --- generation -----------------------------------------------------------------------------------


@dataclass
class Case:
    """One generated mission and scenario, as plain data (written to YAML by :func:`mission_yaml`)."""

    index: int
    sim_seed: int
    grid: list[list[bool]]  # True = blocked, the mission map
    keypoints: dict[str, Cell]
    start: str
    facing: str
    bearings: dict[str, float]
    grid_style: str = "hash"  # hash | digits | list | list-digits
    robot: dict[str, float] = field(default_factory=dict)
    world: list[list[bool]] | None = None  # ground truth when it differs
    world_kind: str = ""  # "", "benign" or "cut"
    obstacles: list[dict[str, Any]] = field(default_factory=list)
    faults: list[dict[str, Any]] = field(default_factory=list)
    timeout_s: float | None = None
    planned: int = 0

    @property
    def rows(self) -> int:
        return len(self.grid)

    @property
    def cols(self) -> int:
        return len(self.grid[0])

    def truth(self) -> list[list[bool]]:
        return self.world if self.world is not None else self.grid


def bfs(grid: list[list[bool]], start: Cell, extra_blocked: Iterable[Cell] = ()) -> set[Cell]:
    """Cells 4-connected to ``start`` over free cells (``extra_blocked`` counts as walls)."""
    rows, cols = len(grid), len(grid[0])
    walls = set(extra_blocked)
    if grid[start[0]][start[1]] or start in walls:
        return set()
    seen = {start}
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        for dr, dc in STEPS:
            n = (r + dr, c + dc)
            if 0 <= n[0] < rows and 0 <= n[1] < cols and n not in seen and not grid[n[0]][n[1]] and n not in walls:
                seen.add(n)
                queue.append(n)
    return seen


def _random_grid(rng: random.Random) -> list[list[bool]]:
    rows, cols = rng.randint(5, 40), rng.randint(5, 40)
    density = rng.choice([0.0, rng.uniform(0.0, 0.15), rng.uniform(0.1, 0.3), rng.uniform(0.2, 0.4)])
    grid = [[rng.random() < density for _ in range(cols)] for _ in range(rows)]
    for _ in range(rng.randint(0, 4)):  # a few straight walls, like shelves
        r, c = rng.randrange(rows), rng.randrange(cols)
        dr, dc = rng.choice(STEPS)
        for _ in range(rng.randint(2, max(2, max(rows, cols) // 2))):
            if 0 <= r < rows and 0 <= c < cols:
                grid[r][c] = True
            r, c = r + dr, c + dc
    return grid


def _bearings(rng: random.Random) -> dict[str, float]:
    """Clockwise bearings, each gap 90 +- up to 35 degrees, never all four 90 apart."""
    while True:
        gaps = [90 + rng.uniform(-35, 35) for _ in range(3)]
        last = 360 - sum(gaps)
        if 55 <= last <= 125:
            break
    forward = rng.uniform(0, 360)
    values = [forward]
    for g in gaps:
        values.append(values[-1] + g)
    out = {}
    for name, v in zip(FACINGS, values):
        v = round(v % 360, 2)
        out[name] = 0.0 if v >= 360 else v
    return out


def _walk(rng: random.Random, truth: list[list[bool]], start: Cell, length: int) -> list[Cell]:
    """A random 4-connected walk over free cells, not stepping straight back when it can avoid it."""
    rows, cols = len(truth), len(truth[0])
    path = [start]
    for _ in range(length - 1):
        r, c = path[-1]
        options = [
            (r + dr, c + dc)
            for dr, dc in STEPS
            if 0 <= r + dr < rows and 0 <= c + dc < cols and not truth[r + dr][c + dc]
        ]
        if len(path) > 1 and len(options) > 1 and path[-2] in options:
            options.remove(path[-2])
        if not options:
            break
        path.append(rng.choice(options))
    return path


def generate(seed: int, index: int) -> Case:
    """The mission part of case ``index`` (the scenario needs the planned route: :func:`add_scenario`)."""
    rng = random.Random(f"btnav-soak:{seed}:{index}")
    for _ in range(1000):
        grid = _random_grid(rng)
        free = [(r, c) for r, row in enumerate(grid) for c, b in enumerate(row) if not b]
        if not free:
            continue
        start = rng.choice(free)
        reach = sorted(bfs(grid, start))
        n = rng.randint(2, 12)
        if len(reach) < max(n, 6):
            continue  # too small a free area around the start: regenerate
        others = rng.sample([c for c in reach if c != start], n - 1)
        break
    else:  # pragma: no cover - 1000 unlucky draws
        raise RuntimeError(f"case {index}: no usable grid")
    names = rng.sample(NAMES, len(NAMES))
    keypoints = {"home": start}
    for i, cell in enumerate(others):
        keypoints[f"{names[i % len(names)]}-{i}"] = cell
    style = rng.choices(["hash", "digits", "list", "list-digits"], [70, 10, 10, 10])[0]
    return Case(
        index=index,
        sim_seed=seed * 1_000_003 + index,
        grid=grid,
        keypoints=keypoints,
        start="home",
        facing=rng.choice(FACINGS),
        bearings=_bearings(rng),
        grid_style=style,
    )


def profile_robot(profile: str) -> dict[str, Any]:
    """The ``robot:`` mapping of a profile: ``missions/scenarios/<profile>.yaml``, or a path."""
    import yaml

    path = Path(profile) if profile.endswith((".yaml", ".yml")) else PROFILES / f"{profile}.yaml"
    doc = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    if not isinstance(doc, dict) or set(doc) - {"robot"}:
        raise SystemExit(f"{path}: a soak profile holds only robot: (the soak makes the world)")
    return dict(doc.get("robot") or {})


def add_scenario(case: Case, route_cells: list[Cell], seed: int, robot: dict[str, Any]) -> None:
    """The profile's robot, an optional ground-truth world, moving obstacles and fault windows for ``case``."""
    rng = random.Random(f"btnav-soak-scenario:{seed}:{case.index}")
    case.robot = dict(robot)
    kp_cells = set(case.keypoints.values())
    start = case.keypoints[case.start]
    roll = rng.random()
    if roll < 0.08:
        _add_benign_wall(case, rng, kp_cells, start)
    elif roll < 0.13:
        _add_cutting_wall(case, rng, kp_cells, start)
    truth = case.truth()
    free = [(r, c) for r, row in enumerate(truth) for c, b in enumerate(row) if not b]
    on_route = [c for c in route_cells if not truth[c[0]][c[1]]] or free
    for _ in range(rng.randint(0, 4)):
        near = rng.choice(on_route) if rng.random() < 0.6 else rng.choice(free)
        from_s = round(rng.uniform(0, 60), 2)
        if rng.random() < 0.5:
            ob: dict[str, Any] = {"cell": list(near), "from_s": from_s}
            if rng.random() < 0.75:
                ob["to_s"] = round(from_s + rng.uniform(0.5, 60), 2)
        else:
            walk = _walk(rng, truth, near, rng.randint(2, 15))
            ob = {"walk": [list(c) for c in walk], "from_s": from_s, "step_s": round(rng.uniform(0.5, 3), 2)}
            if rng.random() < 0.2:
                ob["to_s"] = round(from_s + rng.uniform(1, 60), 2)
        case.obstacles.append(ob)
    if rng.random() < 0.1:
        from_s = round(rng.uniform(0, 100), 2)
        length = rng.uniform(5, 20) if rng.random() < 0.15 else rng.uniform(0.1, 3)
        case.faults.append(
            {
                "sensor": rng.choice(["compass", "range", "encoders"]),
                "kind": rng.choice(["error", "none", "stuck"]),
                "from_s": from_s,
                "to_s": round(from_s + length, 2),
            }
        )


def _add_benign_wall(case: Case, rng: random.Random, kp_cells: set[Cell], start: Cell) -> None:
    """A short straight wall on free cells that leaves every key point reachable."""
    for _ in range(30):
        world = [row[:] for row in case.grid]
        r, c = rng.randrange(case.rows), rng.randrange(case.cols)
        dr, dc = rng.choice(STEPS)
        changed = False
        for _ in range(rng.randint(1, 6)):
            if 0 <= r < case.rows and 0 <= c < case.cols and not world[r][c] and (r, c) not in kp_cells:
                world[r][c] = changed = True
            r, c = r + dr, c + dc
        if changed and kp_cells <= bfs(world, start):
            case.world, case.world_kind = world, "benign"
            return


def _add_cutting_wall(case: Case, rng: random.Random, kp_cells: set[Cell], start: Cell) -> None:
    """Wall in one key point (not the start) by blocking its free neighbours."""
    targets = [c for name, c in case.keypoints.items() if name != case.start]
    rng.shuffle(targets)
    for r, c in targets:
        world = [row[:] for row in case.grid]
        for dr, dc in STEPS:
            n = (r + dr, c + dc)
            if 0 <= n[0] < case.rows and 0 <= n[1] < case.cols and n not in kp_cells:
                world[n[0]][n[1]] = True
        if (r, c) not in bfs(world, start):
            case.world, case.world_kind = world, "cut"
            return


def expectation(case: Case) -> str:
    """What a correct robot can do in this case: feasible, or why not."""
    truth = case.truth()
    start = case.keypoints[case.start]
    # a fixed cell without to_s stays for good; walkers leave (after their last cell, or at to_s)
    permanent = {tuple(o["cell"]) for o in case.obstacles if "cell" in o and "to_s" not in o}
    reach = bfs(truth, start)
    cells = set(case.keypoints.values())
    if not cells <= reach:
        return "infeasible: world walls a key point in"
    if start in permanent or cells & permanent or not cells <= bfs(truth, start, permanent):
        return "maybe infeasible: a permanent obstacle"  # it appears at from_s, or waits for the robot to leave
    if case.faults:
        return "feasible, with a fault window"
    return "feasible"


# --- YAML -----------------------------------------------------------------------------------------


def _q(text: str) -> str:
    return json.dumps(text, ensure_ascii=False)


def _grid_yaml(grid: list[list[bool]], style: str, indent: str) -> str:
    blocked, free = ("1", "0") if "digits" in style else ("#", ".")
    rows = ["".join(blocked if b else free for b in row) for row in grid]
    if style.startswith("list"):
        # digit rows go unquoted half the time: the loader must read `- 0010` as a row, not a number
        plain = style == "list-digits" and grid[0][0] is False
        return f"{indent}grid:\n" + "".join(f"{indent}  - {r if plain else _q(r)}\n" for r in rows)
    return f"{indent}grid: |\n" + "".join(f"{indent}    {r}\n" for r in rows)


def mission_yaml(case: Case) -> str:
    kps = "".join(f"  {_q(name)}: [{r}, {c}]\n" for name, (r, c) in case.keypoints.items())
    b = case.bearings
    text = (
        f"# btnav soak case {case.index} (sim seed {case.sim_seed})\n"
        f"version: 1\nname: soak-{case.index}\n"
        f"map:\n  cell_size_cm: 60.96\n{_grid_yaml(case.grid, case.grid_style, '  ')}"
        f"keypoints:\n{kps}start: {_q(case.start)}\nstart_facing: {case.facing}\n"
        f"bearings: {{forward: {b['forward']}, right: {b['right']}, backward: {b['backward']}, left: {b['left']}}}\n"
    )
    if case.timeout_s is not None:
        text += f"behaviour: {{mission_timeout_s: {case.timeout_s}}}\n"
    return text


def _flow(d: dict[str, Any]) -> str:
    return "{" + ", ".join(f"{k}: {json.dumps(v)}" for k, v in d.items()) + "}"


def scenario_yaml(case: Case) -> str:
    text = f"# btnav soak case {case.index}: {expectation(case)}\nrobot: {_flow(case.robot)}\n"
    if case.world is not None:
        text += f"world:  # {case.world_kind}\n{_grid_yaml(case.world, 'hash', '  ')}"
    if case.obstacles:
        text += "obstacles:\n" + "".join(f"  - {_flow(o)}\n" for o in case.obstacles)
    if case.faults:
        text += "faults:\n" + "".join(f"  - {_flow(f)}\n" for f in case.faults)
    return text


def write_case(case: Case, folder: Path) -> tuple[Path, Path]:
    folder.mkdir(parents=True, exist_ok=True)
    m, s = folder / "mission.yaml", folder / "scenario.yaml"
    m.write_text(mission_yaml(case), encoding="utf-8")
    s.write_text(scenario_yaml(case), encoding="utf-8")
    return m, s


# --- running --------------------------------------------------------------------------------------


def _on_alarm(signum: int, frame: Any) -> None:
    raise CaseHang("wall-clock limit reached")


def build_case(seed: int, index: int, folder: Path, robot: dict[str, Any]) -> tuple[Case, Any, Any, Any]:
    """Generate case ``index`` with ``robot``, write it to ``folder`` and load it back: (case, mission,
    scenario, route)."""
    from btnav.formats.mission import load_mission
    from btnav.formats.scenario import load_scenario
    from btnav.planning import plan_route

    case = generate(seed, index)
    mpath, _ = write_case(case, folder)
    route = plan_route(load_mission(mpath))
    case.planned = route.length
    case.timeout_s = SECONDS_PER_CELL * route.length + SECONDS_EXTRA
    cells = [cell for leg in route.legs for cell in leg.path[1:-1]]
    add_scenario(case, cells, seed, robot)
    mpath, spath = write_case(case, folder)
    mission = load_mission(mpath)
    return case, mission, load_scenario(spath, mission), route


def run_once(mission: Any, scenario: Any, case: Case) -> tuple[Any, list[int]]:
    """One run on the simulator: the runner's result (its status judged by the truth) and the cell the
    simulated robot really ends in."""
    from btnav.drivers.sim import build_sim_drivers
    from btnav.runner.loop import Runner

    drivers = build_sim_drivers(mission, scenario, seed=case.sim_seed)
    try:
        result = Runner(mission, drivers, max_time_s=case.timeout_s).run()
        return result, list(drivers.world.cell())
    finally:
        drivers.close()


def run_case(args: tuple[int, int, float, bool, str, dict[str, Any]]) -> dict[str, Any]:
    """Build and run one case of a profile, catching everything; the row the report is made of."""
    seed, index, wall_limit_s, twice, profile, robot = args
    row: dict[str, Any] = {"index": index, "seed": seed, "outcome": "crash", "profile": profile}
    t0 = time.perf_counter()
    old = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, wall_limit_s)
    try:
        with tempfile.TemporaryDirectory(prefix="btnav-soak-") as tmp:
            stage = "build"
            case, mission, scenario, route = build_case(seed, index, Path(tmp), robot)
            row.update(
                sim_seed=case.sim_seed,
                size=[case.rows, case.cols],
                keypoints=len(case.keypoints),
                planned=route.length,
                expect=expectation(case),
                world=case.world_kind,
                obstacles=len(case.obstacles),
                faults=len(case.faults),
                timeout_s=case.timeout_s,
            )
            stage = "run"
            result, true_cell = run_once(mission, scenario, case)
            row.update(result.as_json())
            row["true_cell"] = true_cell
            row["lost"] = true_cell != list(result.final_cell)  # the robot's belief is not where it is
            row["outcome"] = result.status
            order = list(route.order)
            names = [n for n in order if n != case.start]
            row["each_once"] = sorted(result.visited[:-1]) == sorted(names) and len(result.visited) == len(order) - 1
            row["ends_home"] = bool(result.visited) and result.visited[-1] == case.start
            row["believed_success"] = set(result.visited) == set(case.keypoints) and row["ends_home"]
            row["false_success"] = row["believed_success"] and result.status != "success"
            row["ratio"] = result.cells_travelled / route.length if route.length else None
            if twice:
                again = run_once(mission, scenario, case)[0].as_json()
                row["deterministic"] = again == result.as_json()
    except CaseHang:
        row["outcome"] = "hang"
        row["traceback"] = traceback.format_exc()
    except BaseException as exc:  # noqa: BLE001 - the soak reports every way a case can go wrong
        row["outcome"] = "crash"
        row["stage"] = stage if "stage" in locals() else "generate"
        row["error"] = f"{type(exc).__name__}: {exc}"
        row["traceback"] = traceback.format_exc()
        if isinstance(exc, KeyboardInterrupt):
            raise
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    row["wall_s"] = time.perf_counter() - t0
    return row


# --- report ---------------------------------------------------------------------------------------


def normalise(reason: str) -> str:
    """A reason with cells, names and numbers taken out, so that like failures group together."""
    text = re.sub(r"\(\s*-?\d+\s*,\s*-?\d+\s*\)", "(r, c)", reason)
    text = re.sub(r"\[\s*-?\d+\s*,\s*-?\d+\s*\]", "[r, c]", text)
    text = re.sub(r"'[^']*'", "'K'", text)
    text = re.sub(r"[^\s,;()']+-\d+\b|\bhome\b", "K", text)  # key point names: word-N and home
    text = re.sub(r"K(, K)+", "K, ...", text)
    text = re.sub(r"\d+(\.\d+)?", "N", text)
    return re.sub(r"(; K, N cm off)+", "; ...", text)  # the truth's list of missed key points


def _pct(values: list[float], q: float) -> float:
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def _repro(row: dict[str, Any]) -> str:
    return (
        f"python -m bench.soak --profile {row['profile']} --seed {row['seed']} --only {row['index']} "
        f"--dump /tmp/soak-{row['index']}"
    )


def summary(by_profile: dict[str, list[dict[str, Any]]], wall_s: float, argv: str) -> str:
    """The table across profiles: true successes, false successes (belief without truth), collisions."""
    out = [
        f"# btnav soak: {sum(map(len, by_profile.values()))} random missions on the simulator",
        "",
        f"`{argv}` — {wall_s:.1f} s wall",
        "",
        "| profile | runs | true success | believed success | false successes | collisions (runs) "
        "| failures | crashes / hangs |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for profile, rows in by_profile.items():
        c = Counter(r["outcome"] for r in rows)
        believed = sum(bool(r.get("believed_success")) for r in rows)
        false = sum(bool(r.get("false_success")) for r in rows)
        hit = sum(bool(r.get("collisions")) for r in rows)
        out.append(
            f"| {profile} | {len(rows)} | {c['success']} | {believed} | {false} | {hit} | {c['failure']} "
            f"| {c['crash'] + c['hang']} |"
        )
    return "\n".join(out)


def report(profile: str, rows: list[dict[str, Any]]) -> str:
    """The details of one profile's runs: outcomes, reasons, crashes, collisions, successes, suspicions."""
    rows = sorted(rows, key=lambda r: r["index"])
    out = [f"# Profile {profile}: {len(rows)} runs", ""]
    by_outcome = Counter(r["outcome"] for r in rows)
    collided = [r for r in rows if r.get("collisions")]
    out += ["| outcome | runs |", "|---|---|"]
    out += [f"| {k} | {by_outcome.get(k, 0)} |" for k in ("success", "failure", "crash", "hang")]
    out += [f"| collisions (runs with > 0) | {len(collided)} |", ""]

    out += ["## By expectation", "", "| expectation | runs | success | failure | crash/hang |", "|---|---|---|---|---|"]
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[r.get("expect", "(not built)")].append(r)
    for name, rs in sorted(groups.items()):
        c = Counter(r["outcome"] for r in rs)
        out.append(f"| {name} | {len(rs)} | {c['success']} | {c['failure']} | {c['crash'] + c['hang']} |")
    out.append("")

    failures = [r for r in rows if r["outcome"] == "failure"]
    out += [f"## Failures by reason ({len(failures)})", ""]
    if failures:
        out += ["| reason (normalised) | runs | expectations | first cases |", "|---|---|---|---|"]
        by_reason: dict[str, list[dict[str, Any]]] = defaultdict(list)
        for r in failures:
            by_reason[normalise(r.get("reason", ""))].append(r)
        for reason, rs in sorted(by_reason.items(), key=lambda kv: -len(kv[1])):
            kinds = Counter(r.get("expect", "?") for r in rs)
            shown = ", ".join(f"{k}: {v}" for k, v in kinds.most_common())
            first = ", ".join(str(r["index"]) for r in rs[:5])
            out.append(f"| {reason.replace('|', '/')} | {len(rs)} | {shown} | {first} |")
        out.append("")

    bad = [r for r in rows if r["outcome"] in ("crash", "hang")]
    out += [f"## Crashes and hangs ({len(bad)})", ""]
    if bad:
        kinds = Counter((r["outcome"], r.get("error", "hang").split(":")[0]) for r in bad)
        out += [f"- {k[0]} {k[1]}: {v}" for k, v in kinds.most_common()]
        for r in bad[:5]:
            out += ["", f"case {r['index']} (`{_repro(r)}`):", "", "```", r.get("traceback", "").rstrip(), "```"]
        out.append("")

    out += [f"## Collisions ({len(collided)} runs, {sum(r['collisions'] for r in collided)} in all)", ""]
    if collided:
        out += [f"- case {r['index']} sim seed {r['sim_seed']}: {r.get('reason', '')}" for r in collided[:20]]
        out.append("")

    wins = [r for r in rows if r["outcome"] == "success"]
    out += [f"## Successes ({len(wins)})", ""]
    if wins:
        ratios = [r["ratio"] for r in wins if r.get("ratio") is not None]
        clean = [r["ratio"] for r in wins if r.get("ratio") is not None and not r["obstacles"] and not r["world"]]
        out += [
            f"- every key point visited exactly once: {sum(r['each_once'] for r in wins)} of {len(wins)}",
            f"- visited order ends at home: {sum(r['ends_home'] for r in wins)} of {len(wins)}",
            f"- the simulated robot really ends in the home cell: {sum(not r['lost'] for r in wins)} of {len(wins)}",
            "",
            "| cells travelled / planned length | runs | median | p95 | max | min |",
            "|---|---|---|---|---|---|",
        ]
        for label, vs in (("all successes", ratios), ("no obstacles, no world change", clean)):
            if vs:
                out.append(
                    f"| {label} | {len(vs)} | {statistics.median(vs):.3f} | {_pct(vs, 0.95):.3f} "
                    f"| {max(vs):.3f} | {min(vs):.3f} |"
                )
        out.append("")

    false = [r for r in rows if r.get("false_success")]
    out += [f"## False successes: {len(false)} runs believed they visited everything and truly did not", ""]
    out += [f"- case {r['index']}: {r.get('reason', '')} — `{_repro(r)}`" for r in false[:10]]
    out += [""] if false else []
    checked = [r for r in rows if "deterministic" in r]
    if checked:
        diff = [r["index"] for r in checked if not r["deterministic"]]
        out += [f"## Determinism: {len(checked)} cases run twice, {len(diff)} differ {diff[:10]}", ""]
    lost = [r for r in rows if r.get("lost")]
    out += [
        f"## Dead reckoning: {len(lost)} of {sum('lost' in r for r in rows)} runs end with the robot believing "
        "itself in another cell than the one it is in",
        "",
    ]

    sus = suspicious(rows)
    out += [f"## Suspicious ({len(sus)})", ""]
    by_kind: dict[str, list[tuple[dict[str, Any], str]]] = defaultdict(list)
    for r, why in sus:
        by_kind[normalise(why.split(":")[0])].append((r, why))
    for kind, items in sorted(by_kind.items(), key=lambda kv: -len(kv[1])):
        out.append(f"- **{kind}**: {len(items)} (cases {', '.join(str(r['index']) for r, _ in items[:12])})")
        out += [f"  - case {r['index']}: {why} — `{_repro(r)}`" for r, why in items[:3]]
    walls = [r["wall_s"] for r in rows]
    out += [
        "",
        f"{profile}: wall time per case: median {statistics.median(walls):.2f} s, max {max(walls):.2f} s; "
        f"simulated {sum(r.get('time_s', 0) for r in rows):.0f} s in all.",
    ]
    return "\n".join(out)


def suspicious(rows: list[dict[str, Any]]) -> list[tuple[dict[str, Any], str]]:
    """Results a correct robot should not give."""
    out = []
    for r in rows:
        expect = r.get("expect", "")
        if r["outcome"] == "success":
            if not r["each_once"]:
                out.append((r, f"success but visited {r['visited']}"))
            if not r["ends_home"]:
                out.append((r, "success but the visits do not end at home"))
            if r.get("lost"):
                out.append((r, f"success, but the robot really is in {r['true_cell']}, not home {r['final_cell']}"))
            if r.get("ratio") is not None and r["ratio"] < 1:
                out.append((r, f"success with fewer cells than planned ({r['cells_travelled']} < {r['planned']})"))
            if expect.startswith("infeasible"):
                out.append((r, f"success although {expect}"))
        elif r["outcome"] == "failure":
            if expect == "feasible" and not r.get("obstacles"):
                out.append((r, f"failure in a feasible case without obstacles: {r.get('reason')}"))
            if r.get("world") == "cut" and "could not reach" not in r.get("reason", ""):
                out.append((r, f"walled-in key point, but the reason does not name it: {r.get('reason')}"))
    return out


def run_shipped(args: tuple[str, str, int]) -> dict[str, Any]:
    """One shipped mission on one profile with one seed: the row of the mission table."""
    from btnav.drivers.sim import build_sim_drivers
    from btnav.formats.mission import load_mission
    from btnav.formats.scenario import load_scenario
    from btnav.runner.loop import Runner

    mission_path, profile, seed = args
    mission = load_mission(mission_path)
    path = Path(profile) if profile.endswith((".yaml", ".yml")) else PROFILES / f"{profile}.yaml"
    drivers = build_sim_drivers(mission, load_scenario(path, mission), seed=seed)
    try:
        result = Runner(mission, drivers).run()
    finally:
        drivers.close()
    truth = result.truth or {}
    return {
        "mission": Path(mission_path).stem,
        "profile": profile,
        "seed": seed,
        "status": result.status,
        "reason": result.reason,
        "believed": len(result.visited),
        "keypoints": len(mission.keypoints),
        "truly": len(truth.get("visited", [])),
        "wrong_cells": truth.get("wrong_cell_arrivals", 0),
        "cells": result.cells_travelled,
        "max_error_cm": truth.get("max_error_cm", 0.0),
        "collisions": result.collisions,
        "time_s": result.time_s,
    }


def shipped_table(profiles: list[str], seeds: int, jobs: int) -> str:
    """Every shipped mission x ``seeds`` seeds on every profile, one row each, and the totals per profile."""
    missions = sorted(str(p) for p in (PROFILES.parent).glob("*.yaml"))
    tasks = [(m, p, seed) for p in profiles for m in missions for seed in range(1, seeds + 1)]
    if jobs <= 1:
        rows = list(map(run_shipped, tasks))
    else:
        with multiprocessing.get_context("fork").Pool(jobs) as pool:
            rows = pool.map(run_shipped, tasks, chunksize=1)
    out = [
        "| profile | mission | seed | status | key points believed / truly | wrong-cell arrivals | worst error "
        "| collisions | time | reason |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        out.append(
            f"| {r['profile']} | {r['mission']} | {r['seed']} | {r['status']} | {r['believed']} / {r['truly']} of "
            f"{r['keypoints']} | {r['wrong_cells']} of {r['cells']} | {r['max_error_cm']:.0f} cm | {r['collisions']} "
            f"| {r['time_s']:.0f} s | {r['reason'].replace('|', '/')} |"
        )
    out += ["", "| profile | runs | true successes | collisions |", "|---|---|---|---|"]
    for p in profiles:
        rs = [r for r in rows if r["profile"] == p]
        wins = sum(r["status"] == "success" for r in rs)
        out.append(f"| {p} | {len(rs)} | {wins} | {sum(r['collisions'] > 0 for r in rs)} |")
    return "\n".join(out)


def run_all(
    count: int, seed: int, jobs: int, wall_limit_s: float, check_every: int, profiles: dict[str, dict[str, Any]]
) -> list[dict[str, Any]]:
    """Every case of every profile (each profile runs the same missions, worlds and people)."""
    tasks = [
        (seed, i, wall_limit_s, check_every > 0 and i % check_every == 0, name, robot)
        for name, robot in profiles.items()
        for i in range(count)
    ]
    rows: list[dict[str, Any]] = []
    show = sys.stderr.isatty()
    if jobs <= 1:
        iterator: Iterable[dict[str, Any]] = map(run_case, tasks)
        pool = None
    else:
        pool = multiprocessing.get_context("fork").Pool(jobs, maxtasksperchild=200)
        iterator = pool.imap_unordered(run_case, tasks, chunksize=2)
    try:
        for row in iterator:
            rows.append(row)
            if show and len(rows) % 10 == 0:
                print(f"\r{len(rows)}/{len(tasks)}", end="", file=sys.stderr, flush=True)
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    if show:
        print(file=sys.stderr)
    return rows


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m bench.soak", description=__doc__.splitlines()[0])
    p.add_argument(
        "--profile",
        action="append",
        metavar="NAME",
        help="the simulated robot: a missions/scenarios/ file by name or a path; repeat for several "
        "(default paper-robot)",
    )
    p.add_argument("--count", type=int, default=1000, help="random cases per profile (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the whole soak (default 0)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--case-timeout", type=float, default=300.0, help="wall seconds before a case counts as hung")
    p.add_argument("--check-every", type=int, default=25, help="run every Nth case twice for determinism (0: off)")
    p.add_argument("--only", type=int, metavar="N", help="run case N alone and print its row as JSON")
    p.add_argument("--dump", metavar="DIR", help="with --only: write the case's mission.yaml and scenario.yaml here")
    p.add_argument("--out", metavar="FILE", help="also write every case's row as JSON Lines")
    p.add_argument("--shipped", action="store_true", help="run the shipped missions on each profile instead")
    p.add_argument("--seeds", type=int, default=3, help="with --shipped: seeds 1..N per mission (default 3)")
    args = p.parse_args(argv)
    profiles = {name: profile_robot(name) for name in args.profile or ["paper-robot"]}
    if args.shipped:
        print(shipped_table(list(profiles), args.seeds, args.jobs))
        return
    if args.only is not None:
        name, robot = next(iter(profiles.items()))
        if args.dump:
            case, _, _, _ = build_case(args.seed, args.only, Path(args.dump), robot)
            print(f"wrote {args.dump}/mission.yaml and scenario.yaml ({expectation(case)}); reproduce with:")
            print(
                f"  btnav run {args.dump}/mission.yaml --scenario {args.dump}/scenario.yaml "
                f"--seed {case.sim_seed} --json"
            )
        row = run_case((args.seed, args.only, args.case_timeout, True, name, robot))
        tb = row.pop("traceback", None)
        print(json.dumps(row, indent=1))
        if tb:
            print(tb)
        return
    t0 = time.perf_counter()
    rows = run_all(args.count, args.seed, args.jobs, args.case_timeout, args.check_every, profiles)
    wall = time.perf_counter() - t0
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            for row in sorted(rows, key=lambda r: (r["profile"], r["index"])):
                fh.write(json.dumps(row) + "\n")
    by_profile = {name: [r for r in rows if r["profile"] == name] for name in profiles}
    shown = " ".join(["python -m bench.soak", *(argv if argv is not None else sys.argv[1:])])
    print(summary(by_profile, wall, shown))
    for name, profile_rows in by_profile.items():
        print()
        print(report(name, profile_rows))


if __name__ == "__main__":
    main()
