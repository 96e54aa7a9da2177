"""Fuzz the mission and scenario loaders: generated and mutated files, MissionError or success, nothing else.

Run: .venv/bin/python -m bench.fuzz [--count 10000] [--seed 0]

``--count`` mission files and as many scenario files (each against a valid mission, sometimes one it was
not written for) go through ``load_mission`` / ``load_scenario``. Inputs are the shipped examples and
soak-style generated missions, mutated by a seeded loop: characters deleted, inserted or replaced,
lines swapped, duplicated or re-indented, keys duplicated, values swapped for wrong types, huge or
non-finite numbers, tags (``!!python/...``), anchors and aliases, deep nesting, odd unicode and raw bytes;
plus generated documents over the real field names. What a load accepts is driven further: the route is
planned and a simulated run goes a few ticks, so a value the loader lets through but the engine cannot
take shows up too.

Checked for every input: no exception but MissionError; ``str(error)`` is one line (Python's
``splitlines``) with no control characters; it carries a line number (the file was text, so there is a
position); the line is inside the file. Then a few special inputs run in a subprocess with a time and
memory limit: a billion-laughs alias bomb at growing sizes, /dev/zero, an empty map file, a file near
the size limit. Prints a markdown summary; failing inputs are saved to ``--save`` for reproduction.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import random
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import unicodedata
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import yaml

from btnav.errors import MissionError
from btnav.formats.mission import (
    Bearings,
    BehaviourConfig,
    DriversConfig,
    Mission,
    PlannerConfig,
    RobotConfig,
    load_mission,
)
from btnav.formats.scenario import Fault, SimRobotConfig, load_scenario

REPO = Path(__file__).resolve().parents[1]
MISSIONS = REPO / "missions"


def field_names(cls: type) -> list[str]:
    """The keys a section accepts, from the same dataclass the loader builds."""
    return [f.name for f in dataclasses.fields(cls)]


#: Words the loaders know, so that generated documents reach past the unknown-key check.
MISSION_KEYS = {
    "version": None,
    "name": None,
    "map": ["cell_size_cm", "grid", "file"],
    "keypoints": ["home", "a", "b"],
    "start": None,
    "start_facing": None,
    "bearings": field_names(Bearings),
    "planner": field_names(PlannerConfig),
    "behaviour": field_names(BehaviourConfig),
    "robot": field_names(RobotConfig),
    "drivers": field_names(DriversConfig),
}
SCENARIO_KEYS = {
    "world": ["grid", "file"],
    "robot": field_names(SimRobotConfig),
    "obstacles": ["cell", "walk", "from_s", "to_s", "step_s"],
    "faults": field_names(Fault),
}
WORDS = [
    "home",
    "a",
    "b",
    "forward",
    "right",
    "backward",
    "left",
    "auto",
    "exact",
    "anneal",
    "nearest",
    "rising",
    "both",
    "compass",
    "range",
    "encoders",
    "error",
    "none",
    "stuck",
    "hmc5883l",
    "qmc5883l",
]
VALUES = [
    "[]",
    "{}",
    "null",
    "~",
    "true",
    "no",
    "-1",
    "0",
    "-0.0",
    "1e999",
    "-1e999",
    ".nan",
    ".inf",
    "-.inf",
    "99999999999999999999999999",
    "-99999999999999999999",
    "0x1F",
    "0o17",
    "0b101",
    "1_000",
    "1:20",
    "2001-12-14",
    "'text'",
    '"\\u0000"',
    '"\\x85"',
    '"a\\nb"',
    '"\\u2028"',
    "!!python/object/apply:os.system ['true']",
    "!!python/name:os.system",
    "!!binary aGVsbG8=",
    "!!set {a, b}",
    "!!timestamp 2001-12-14",
    "!!omap [{a: 1}]",
    "!!float 3",
    "!!str 3",
    "!!int '3'",
    "!custom x",
    "&anchor 3",
    "*anchor",
    "*undefined",
    "[1, 2]",
    "[0, 0]",
    "[-1, 0]",
    "[1e3, 2]",
    "[1, 2, 3]",
    "[[0, 0], [0, 1]]",
    "[[0, 0], [5, 5]]",
    "{cell: [0, 0]}",
    "|\n  ..\n  .#",
    "1.5",
    "360",
    "359.999",
    "0.0001",
    "'１２'",
    "\ufeff",
    "é",
    "\U0001f916",
    "?",
    "-",
    ":",
    "'",
    '"',
    "%",
    "@",
    "`",
]
CHARS = list(":-[]{},#&*!|>'\"%@`?.10 \t\n\r") + ["\x00", "\x85", "\u2028", "\ufeff", "é", "\x1b", "\u200b", "\\"]


# --- inputs ---------------------------------------------------------------------------------------


def base_missions(rng: random.Random, extra: int) -> list[str]:
    """The shipped missions plus ``extra`` generated ones (soak-style random grids and key points)."""
    from bench.soak import generate, mission_yaml

    texts = [p.read_text(encoding="utf-8") for p in sorted(MISSIONS.glob("*.yaml"))]
    for i in range(extra):
        case = generate(rng.randrange(10**6), i)
        case.timeout_s = rng.choice([None, 600.0])
        texts.append(mission_yaml(case))
    return texts


def base_scenarios() -> list[str]:
    """The shipped scenarios and a few that use every field."""
    texts = [p.read_text(encoding="utf-8") for p in sorted((MISSIONS / "scenarios").glob("*.yaml"))]
    texts += [
        "world:\n  grid: |\n    ........\n    ..##....\n    ..##..#.\n    ......#.\n    .#......\n    .#..##..\n"
        "    ....##..\n    ........\n    ..#...#.\n    ........\n"
        "robot: {turn_rate_deg_s: 90, speed_cm_s: 50, drift_cm_per_m: 6}\n"
        "obstacles:\n  - {cell: [0, 0], from_s: 1, to_s: 2}\n  - {walk: [[3, 0], [3, 1], [3, 2]], step_s: 1.5}\n"
        "faults:\n  - {sensor: range, kind: stuck, from_s: 1}\n",
        "obstacles:\n  - cell: [4, 4]\n    from_s: 3\n  - walk:\n      - [6, 0]\n      - [7, 0]\n    step_s: 2\n"
        "    to_s: 9\nfaults: []\n",
    ]
    return texts


def mutate(text: str, rng: random.Random) -> str:
    """One to four random edits of ``text``."""
    for _ in range(rng.choice([1, 1, 1, 2, 2, 3, 4])):
        text = rng.choice(_MUTATORS)(text, rng)
    return text


def _pos(text: str, rng: random.Random) -> int:
    return rng.randrange(len(text) + 1)


def _m_delete(text: str, rng: random.Random) -> str:
    i = _pos(text, rng)
    return text[:i] + text[i + rng.randint(1, 3) :]


def _m_insert(text: str, rng: random.Random) -> str:
    i = _pos(text, rng)
    return text[:i] + rng.choice(CHARS) + text[i:]


def _m_replace(text: str, rng: random.Random) -> str:
    i = _pos(text, rng)
    return text[:i] + rng.choice(CHARS) + text[i + 1 :]


def _lines(text: str) -> list[str]:
    return text.split("\n")


def _m_swap_lines(text: str, rng: random.Random) -> str:
    lines = _lines(text)
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    lines[i], lines[j] = lines[j], lines[i]
    return "\n".join(lines)


def _m_dup_line(text: str, rng: random.Random) -> str:
    """Duplicate a line: for a ``key: value`` line that is a duplicate key."""
    lines = _lines(text)
    i = rng.randrange(len(lines))
    lines.insert(i, lines[i])
    return "\n".join(lines)


def _m_drop_line(text: str, rng: random.Random) -> str:
    lines = _lines(text)
    del lines[rng.randrange(len(lines))]
    return "\n".join(lines)


def _m_indent(text: str, rng: random.Random) -> str:
    lines = _lines(text)
    i = rng.randrange(len(lines))
    lines[i] = rng.choice([" ", "  ", "\t", "    "]) + lines[i] if rng.random() < 0.6 else lines[i].lstrip()
    return "\n".join(lines)


def _m_value(text: str, rng: random.Random) -> str:
    """Swap one value (after ``: `` or inside a flow list) for a wrong type, a huge number, a tag..."""
    spots = [m.end() for m in re.finditer(r": |\[|, ", text)]
    if not spots:
        return text + rng.choice(VALUES)
    i = rng.choice(spots)
    end = i
    while end < len(text) and text[end] not in ",]}\n":
        end += 1
    return text[:i] + rng.choice(VALUES) + text[end:]


def _m_number(text: str, rng: random.Random) -> str:
    nums = list(re.finditer(r"-?\d+(\.\d+)?", text))
    if not nums:
        return text
    m = rng.choice(nums)
    new = rng.choice(["-1", "0", "1", "7", "63", "64", "10**30", "1e308", "4e6", "-0", "360", "1.0", "2.5", "00"])
    new = str(10**30) if new == "10**30" else new
    return text[: m.start()] + new + text[m.end() :]


def _m_truncate(text: str, rng: random.Random) -> str:
    return text[: _pos(text, rng)]


def _m_anchor(text: str, rng: random.Random) -> str:
    """Anchor a value and refer to it elsewhere (or to an anchor that does not exist, or a merge key)."""
    lines = _lines(text)
    i = rng.randrange(len(lines))
    if ": " in lines[i]:
        key, _, value = lines[i].partition(": ")
        lines[i] = f"{key}: &x {value}"
    j = rng.randrange(len(lines) + 1)
    pick = rng.choice(["*x", "*y", "<<: *x", "<<: {a: 1}"])
    lines.insert(j, pick if pick.startswith("<<") else f"{rng.choice(list(MISSION_KEYS))}: {pick}")
    return "\n".join(lines)


def _m_nest(text: str, rng: random.Random) -> str:
    depth = rng.choice([5, 50, 200, 400, rng.randint(500, 3000)])
    opener, closer = rng.choice([("[", "]"), ("{a: ", "}")])
    i = rng.choice([m.end() for m in re.finditer(r": ", text)] or [len(text)])
    return text[:i] + opener * depth + "1" + closer * depth + "\n" + text[i:]


def _m_unicode(text: str, rng: random.Random) -> str:
    i = _pos(text, rng)
    junk = rng.choice(
        [
            "\ufeff",
            "\u2028",
            "\u2029",
            "\x85",
            "\u202e",
            "\u200b",
            "１",
            "\U0001f916",
            "\ud800",
            "é" * 50,
            "\x7f",
            "\x0c",
            "\x1b[2J",
        ]
    )
    return text[:i] + junk + text[i:]


def _m_long(text: str, rng: random.Random) -> str:
    i = _pos(text, rng)
    return text[:i] + rng.choice(["a", ".", "#", " ", "9"]) * rng.choice([300, 5000, 100_000]) + text[i:]


_MUTATORS = [
    _m_delete,
    _m_insert,
    _m_replace,
    _m_swap_lines,
    _m_dup_line,
    _m_drop_line,
    _m_indent,
    _m_value,
    _m_value,
    _m_number,
    _m_number,
    _m_truncate,
    _m_anchor,
    _m_nest,
    _m_unicode,
    _m_long,
]


def generated_document(rng: random.Random, keys: dict[str, list[str] | None]) -> str:
    """A random document over the loader's own field names, dumped by PyYAML in a random style."""

    def value(depth: int) -> Any:
        roll = rng.random()
        if depth > 2 or roll < 0.45:
            return rng.choice(
                [
                    None,
                    True,
                    False,
                    0,
                    -1,
                    3,
                    10**20,
                    0.5,
                    359.9,
                    float("inf"),
                    float("nan"),
                    "",
                    rng.choice(WORDS),
                    "x" * rng.randint(1, 20),
                    "..#\n.#.",
                ]
            )
        if roll < 0.7:
            return [value(depth + 1) for _ in range(rng.randint(0, 4))]
        return {rng.choice(WORDS + ["cell", "walk", "grid"]): value(depth + 1) for _ in range(rng.randint(0, 4))}

    doc: dict[str, Any] = {}
    for key in rng.sample(list(keys), rng.randint(1, len(keys))):
        sub = keys[key]
        if sub and rng.random() < 0.7:
            inner = {k: value(1) for k in rng.sample(sub, rng.randint(1, len(sub)))}
            doc[key] = [inner] if key in ("obstacles", "faults") else inner
        else:
            doc[key] = value(0)
    if rng.random() < 0.1:
        doc[rng.choice(["mapp", "keypoint", "planer", "obstacle", "fault", "robots"])] = 1
    return yaml.safe_dump(doc, default_flow_style=rng.choice([None, True, False]), allow_unicode=rng.random() < 0.5)


def to_bytes(text: str, rng: random.Random) -> bytes:
    """Encode, now and then with raw bytes spliced in (invalid UTF-8, NUL, a UTF-16 BOM)."""
    raw = text.encode("utf-8", "surrogatepass")
    if rng.random() < 0.04:
        i = rng.randrange(len(raw) + 1)
        raw = raw[:i] + rng.choice([b"\xff", b"\xc3", b"\x00", b"\xfe\xff", b"\xed\xa0\x80", bytes(rng.randbytes(8))])
        raw += text.encode("utf-8", "surrogatepass")[i:]
    return raw


# --- checking -------------------------------------------------------------------------------------


class Timeout(Exception):
    """One input took longer than the per-input limit."""


def _alarm(signum: int, frame: Any) -> None:
    raise Timeout


def _bad_chars(text: str) -> list[str]:
    return sorted({hex(ord(c)) for c in text if unicodedata.category(c) in ("Cc", "Zl", "Zp")})


def check_error(exc: MissionError, raw: bytes, path: Path) -> list[str]:
    """What is wrong with one MissionError: not one line, control characters, no line, a line past the end."""
    problems = []
    text = str(exc)
    if len(text.splitlines()) != 1:
        problems.append("not one line (splitlines)")
    if bad := _bad_chars(text):
        problems.append(f"control characters in the message {bad}")
    if exc.file is None:
        problems.append("no file")
    if exc.line is None:
        problems.append("no line number")
    elif exc.file == str(path):
        # YAML also breaks lines at a lone \r, NEL, LS and PS; grep and wc count only \n
        text = raw.decode("utf-8", "replace")
        n_lines = max(raw.count(b"\n"), len(re.findall("\r\n|[\r\n\x85\u2028\u2029]", text))) + 1
        if not 1 <= exc.line <= n_lines + 1:
            problems.append(f"line {exc.line} outside the file's {n_lines} lines")
    if exc.column is not None and exc.column < 1:
        problems.append(f"column {exc.column}")
    return problems


def error_kind(exc: MissionError) -> str:
    """The kind of a MissionError: its message with values taken out, cut at the first detail."""
    msg = exc.message
    msg = re.sub(r"'[^']*'|\"[^\"]*\"", "X", msg)
    msg = re.sub(r"\[[^\]]*\]", "[..]", msg)
    msg = re.sub(r"-?\d+(\.\d+)?(e[+-]?\d+)?", "N", msg)
    msg = re.split(r"[;(]", msg)[0]
    return " ".join(msg.split()[:9])


def drive(mission: Mission, scenario: Any = None) -> None:
    """What an accepted file must also survive: a planned route and a few simulated ticks."""
    from btnav.drivers.sim import build_sim_drivers
    from btnav.planning import plan_route
    from btnav.runner.loop import Runner

    plan_route(mission, time_limit_s=0.2)
    drivers = build_sim_drivers(mission, scenario, seed=1)
    try:
        Runner(mission, drivers, max_time_s=1.0).run()
    finally:
        drivers.close()


class Stats:
    def __init__(self) -> None:
        self.inputs = Counter()
        self.accepted = Counter()
        self.kinds: dict[str, Counter] = defaultdict(Counter)
        self.crashes: dict[str, list[dict[str, Any]]] = defaultdict(list)
        self.problems: dict[str, list[dict[str, Any]]] = defaultdict(list)
        self.slow: list[dict[str, Any]] = []
        self.times: dict[str, list[float]] = defaultdict(list)


def one(
    stats: Stats, what: str, raw: bytes, path: Path, mission: Mission | None, save: Path, n: int, limit_s: float
) -> None:
    """Load one input (a scenario against ``mission``), check what comes out and record it."""
    path.write_bytes(raw)
    stats.inputs[what] += 1
    t0 = time.perf_counter()
    signal.setitimer(signal.ITIMER_REAL, limit_s)
    stage = "load"
    try:
        if what == "mission":
            loaded = load_mission(path)
            stage = "drive"
            drive(loaded)
        else:
            assert mission is not None
            scenario = load_scenario(path, mission)
            stage = "drive"
            drive(mission, scenario)
        stats.accepted[what] += 1
    except MissionError as exc:
        if stage == "drive":
            _crash(stats, what, exc, raw, save, n, mission, "drive")
        else:
            stats.kinds[what][error_kind(exc)] += 1
            for problem in check_error(exc, raw, path):
                _keep(stats.problems[f"{what}: {problem}"], raw, save, n, what, str(exc), mission)
    except Timeout:
        _keep(stats.crashes[f"{what}: hang over {limit_s:g} s at {stage}"], raw, save, n, what, "", mission)
    except Exception as exc:  # noqa: BLE001 - every other escape (RecursionError, MemoryError...) is a finding
        _crash(stats, what, exc, raw, save, n, mission, stage)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    dt = time.perf_counter() - t0
    stats.times[what].append(dt)
    if dt > 1.0:
        stats.slow.append({"what": what, "seconds": round(dt, 2), "saved": _save(raw, save, f"slow-{what}-{n}")})


def _crash(
    stats: Stats, what: str, exc: BaseException, raw: bytes, save: Path, n: int, mission: Mission | None, stage: str
) -> None:
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if "/btnav/" in f.filename]
    where = f"{Path(frames[-1].filename).name}:{frames[-1].lineno} {frames[-1].name}" if frames else "?"
    key = f"{what} ({stage}): {type(exc).__name__} at {where}"
    _keep(stats.crashes[key], raw, save, n, what, f"{type(exc).__name__}: {str(exc)[:200]}", mission)


def _save(raw: bytes, save: Path, name: str) -> str:
    save.mkdir(parents=True, exist_ok=True)
    target = save / f"{name}.yaml"
    target.write_bytes(raw)
    return str(target)


def _keep(
    bucket: list[dict[str, Any]], raw: bytes, save: Path, n: int, what: str, message: str, mission: Mission | None
) -> None:
    entry: dict[str, Any] = {"n": n, "message": message}
    if len(bucket) < 3:
        entry["saved"] = _save(raw, save, f"{what}-{n}")
        if what == "scenario" and mission is not None:
            entry["mission"] = mission.path
    bucket.append(entry)


# --- special inputs, each in a subprocess with limits -------------------------------------------------

_PROBE = r"""
import resource, sys, time
resource.setrlimit(resource.RLIMIT_AS, (2 * 1024**3, 2 * 1024**3))
from btnav.errors import MissionError
from btnav.formats.mission import load_mission
t = time.perf_counter()
try:
    load_mission(sys.argv[1])
    out = "accepted"
except MissionError as exc:
    out = "MissionError: " + str(exc)[:160]
except BaseException as exc:
    out = type(exc).__name__ + ": " + str(exc)[:160]
print(f"{time.perf_counter() - t:.2f}|{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024}|{out}")
"""


def probe(path: str, timeout_s: float) -> tuple[str, str, str]:
    """(seconds, peak MB, outcome) of loading ``path`` in a fresh interpreter with 2 GB of address space."""
    try:
        done = subprocess.run(
            [sys.executable, "-c", _PROBE, path], capture_output=True, text=True, timeout=timeout_s, cwd=REPO
        )
    except subprocess.TimeoutExpired:
        return (f">{timeout_s:g}", "?", "HANG (killed)")
    line = (done.stdout.strip().splitlines() or ["?|?|" + done.stderr.strip()[-160:]])[-1]
    secs, mb, out = line.split("|", 2)
    return secs, mb, out


def alias_bomb(levels: int, width: int = 9) -> str:
    lines = [f"a0: &a0 [{', '.join(['lol'] * width)}]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]")
    return "\n".join(lines) + "\n"


def special_inputs(folder: Path, timeout_s: float) -> list[str]:
    rows = ["| input | bytes | seconds | peak MB | outcome |", "|---|---|---|---|---|"]
    mission_head = (
        "name: t\nkeypoints: {home: [0, 0]}\nstart: home\nbearings: {forward: 0, right: 90, backward: 180, left: 270}\n"
    )
    cases: list[tuple[str, str]] = []
    for levels in (4, 5, 6, 7, 8, 9, 10):
        p = folder / f"bomb{levels}.yaml"
        p.write_text(alias_bomb(levels))
        cases.append((f"alias bomb, 9 wide x {levels} deep ({9**levels:.1e} leaves)", str(p)))
    (folder / "empty.txt").write_text("")
    for name, target in (
        ("empty map file", "empty.txt"),
        ("map file /dev/null", "/dev/null"),
        ("map file /dev/zero", "/dev/zero"),
        ("map file is a directory", "."),
    ):
        p = folder / f"map-{name.replace(' ', '-').replace('/', '')}.yaml"
        p.write_text(f"name: t\nmap: {{file: {json.dumps(target)}}}\n{mission_head.split(chr(10), 1)[1]}")
        cases.append((name, str(p)))
    cases.append(("the mission file is /dev/zero", "/dev/zero"))
    p = folder / "deep.yaml"
    p.write_text("name: " + "[" * 1000 + "]" * 1000 + "\n")
    cases.append(("1000 nested lists", str(p)))
    p = folder / "big.yaml"
    with p.open("w") as fh:
        fh.write(mission_head + "map:\n  grid: |\n")
        row = "    " + "." * 2000 + "\n"
        fh.write(row * 1900)  # 3.8 M cells, under the 4 M limit; ~3.8 MB
    cases.append(("2000 x 1900 grid (3.8 MB)", str(p)))
    p = folder / "big-comment.yaml"
    with p.open("w") as fh:
        fh.write(mission_head + "map: {grid: ['.']}\n")
        fh.write(("# " + "x" * 1000 + "\n") * 30_000)  # 30 MB of comments, under the 32 MB limit
    cases.append(("30 MB of comments", str(p)))
    stop_bombs = False
    for label, path in cases:
        size = Path(path).stat().st_size if Path(path).is_file() else 0
        if stop_bombs and label.startswith("alias bomb"):
            rows.append(f"| {label} | {size} | - | - | skipped (a smaller bomb already hung) |")
            continue
        secs, mb, out = probe(path, timeout_s)
        if label.startswith("alias bomb") and secs.startswith(">"):
            stop_bombs = True
        rows.append(f"| {label} | {size} | {secs} | {mb} | {out.replace('|', '/')} |")
    return rows


# --- main -----------------------------------------------------------------------------------------


def run(count: int, seed: int, save: Path, limit_s: float) -> Stats:
    rng = random.Random(f"btnav-fuzz:{seed}")
    stats = Stats()
    missions_texts = base_missions(rng, extra=20)
    scenario_texts = base_scenarios()
    with tempfile.TemporaryDirectory(prefix="btnav-fuzz-") as tmp:
        folder = Path(tmp)
        shutil.copytree(MISSIONS / "maps", folder / "maps")
        (folder / "maps" / "empty.txt").write_text("")
        # valid missions to load scenarios against: the examples and a few generated ones, kept in
        # --save so that a saved scenario can be replayed against its mission
        kept = save / "targets"
        shutil.copytree(MISSIONS / "maps", kept / "maps")
        shutil.copytree(MISSIONS / "maps", save / "maps")  # saved mutated missions may name maps/...
        targets: list[Mission] = []
        for i, text in enumerate(missions_texts[:4] + missions_texts[-6:]):
            p = kept / f"target{i}.yaml"
            p.write_text(text, encoding="utf-8")
            targets.append(load_mission(p))
        mall = next(m for m in targets if m.name == "mall-patrol")
        mpath, spath = folder / "m.yaml", folder / "s.yaml"
        for n in range(count):
            roll = rng.random()
            if roll < 0.15:
                text = generated_document(rng, MISSION_KEYS)
            elif roll < 0.2:
                text = rng.choice(missions_texts)
            else:
                text = mutate(rng.choice(missions_texts), rng)
            one(stats, "mission", to_bytes(text, rng), mpath, None, save, n, limit_s)

            roll = rng.random()
            if roll < 0.15:
                text = generated_document(rng, SCENARIO_KEYS)
            elif roll < 0.2:
                text = rng.choice(scenario_texts)
            else:
                text = mutate(rng.choice(scenario_texts), rng)
            # mostly the mission the scenarios were written for; sometimes another (cross-cases)
            target = mall if rng.random() < 0.7 else rng.choice(targets)
            one(stats, "scenario", to_bytes(text, rng), spath, target, save, n, limit_s)
    return stats


def report(stats: Stats, wall_s: float, argv: str, specials: list[str]) -> str:
    out = [f"# btnav loader fuzz: {sum(stats.inputs.values())} inputs", "", f"`{argv}` — {wall_s:.1f} s wall", ""]
    out += [
        "| file | inputs | accepted (and driven) | MissionError | crash / hang | bad errors | median ms | max ms |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for what in ("mission", "scenario"):
        crashes = sum(len(v) for k, v in stats.crashes.items() if k.startswith(what))
        bad = sum(len(v) for k, v in stats.problems.items() if k.startswith(what))
        errors = sum(stats.kinds[what].values())
        ts = sorted(stats.times[what])
        out.append(
            f"| {what} | {stats.inputs[what]} | {stats.accepted[what]} | {errors} | {crashes} | {bad} "
            f"| {1000 * ts[len(ts) // 2]:.2f} | {1000 * ts[-1]:.0f} |"
        )
    out += [
        "",
        f"## Crashes and hangs ({sum(len(v) for v in stats.crashes.values())})",
        "",
        'Replay a saved mission with `btnav check FILE`, a saved scenario with `python -c "import sys; '
        "from btnav.formats.mission import load_mission; from btnav.formats.scenario import load_scenario; "
        'load_scenario(sys.argv[2], load_mission(sys.argv[1]))" MISSION FILE`.',
        "",
    ]
    for key, items in sorted(stats.crashes.items(), key=lambda kv: -len(kv[1])):
        out.append(f"- **{key}**: {len(items)}")
        for e in items[:3]:
            extra = f" against {e['mission']}" if e.get("mission") else ""
            out.append(f"  - `{e.get('saved', '')}`{extra}: {e['message'][:160]}")
    out += ["", f"## Bad MissionErrors ({sum(len(v) for v in stats.problems.values())})", ""]
    for key, items in sorted(stats.problems.items(), key=lambda kv: -len(kv[1])):
        out.append(f"- **{key}**: {len(items)}")
        for e in items[:3]:
            out.append(f"  - `{e.get('saved', '')}`: {e['message'][:200]!r}")
    out += ["", f"## Slow inputs (> 1 s): {len(stats.slow)}", ""]
    out += [f"- {s['what']} {s['seconds']} s: `{s['saved']}`" for s in stats.slow[:10]]
    for what in ("mission", "scenario"):
        out += [
            "",
            f"## MissionError kinds, {what} ({len(stats.kinds[what])} kinds)",
            "",
            "| kind | count |",
            "|---|---|",
        ]
        out += [f"| {k.replace('|', '/')} | {v} |" for k, v in stats.kinds[what].most_common(30)]
        if len(stats.kinds[what]) > 30:
            rest = sum(v for _, v in stats.kinds[what].most_common()[30:])
            out.append(f"| ({len(stats.kinds[what]) - 30} more kinds) | {rest} |")
    if specials:
        out += ["", "## Special inputs (subprocess, 2 GB address space)", "", *specials]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m bench.fuzz", description=__doc__.splitlines()[0])
    p.add_argument("--count", type=int, default=10_000, help="mission inputs, and as many scenario inputs")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--save",
        default=str(Path(tempfile.gettempdir()) / "btnav-fuzz-findings"),
        help="folder for the inputs that fail a check",
    )
    p.add_argument("--limit", type=float, default=10.0, help="seconds one input may take before it counts as hung")
    p.add_argument("--probe-timeout", type=float, default=30.0, help="seconds for each special input")
    p.add_argument("--no-specials", action="store_true", help="skip the special inputs")
    args = p.parse_args(argv)
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    with contextlib.suppress(ValueError, OSError):  # a runaway input raises MemoryError instead of eating the box
        resource.setrlimit(resource.RLIMIT_AS, (4 * 1024**3, hard))
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 1000))
    old = signal.signal(signal.SIGALRM, _alarm)
    save = Path(args.save)
    if save.exists():
        shutil.rmtree(save)
    t0 = time.perf_counter()
    try:
        stats = run(args.count, args.seed, save, args.limit)
    finally:
        signal.signal(signal.SIGALRM, old)
        with contextlib.suppress(ValueError, OSError):
            resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
    wall = time.perf_counter() - t0
    specials = []
    if not args.no_specials:
        with tempfile.TemporaryDirectory(prefix="btnav-fuzz-special-") as tmp:
            specials = special_inputs(Path(tmp), args.probe_timeout)
    shown = " ".join(["python -m bench.fuzz", *(argv if argv is not None else sys.argv[1:])])
    print(report(stats, wall, shown, specials))


if __name__ == "__main__":
    main()
