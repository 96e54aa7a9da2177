"""Hostile files handed to btnav, and a probe that runs btnav on one in a fresh process under a memory cap
and a timeout. tests/formats/test_hostile.py asserts each refusal; ``python -m bench.fuzz`` reports the
time and peak memory of each. Files are built on demand in a folder (a FIFO, a 16 MB list...).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from tests.helpers import MISSIONS, REPO

PAPER = (MISSIONS / "paper.yaml").read_text()
#: The paper mission with its grid replaced by ``{grid}`` (a YAML value) and one key point at (0, 0).
GRID_MISSION = (
    "map:\n  grid: {grid}\nkeypoints: {{home: [0, 0]}}\nstart: home\n"
    "bearings: {{forward: 0, right: 90, backward: 180, left: 270}}\n"
)
#: What a probe may use: far less than the gigabytes these files took before they were refused early.
MEMORY_CAP_MB = 768


@dataclass(frozen=True)
class Hostile:
    """One hostile input: ``build(folder)`` writes its files, ``args`` run btnav on them (in the folder),
    and btnav must exit ``rc`` with one line on stderr holding ``words``."""

    name: str
    build: Callable[[Path], None]
    args: tuple[str, ...]
    words: str
    rc: int = 2
    env: tuple[tuple[str, str], ...] = ()
    slow: bool = False


@dataclass(frozen=True)
class Probe:
    """How one run of btnav went: exit code, the last line of stderr, wall seconds and peak memory."""

    rc: int | None
    stderr: str
    seconds: float
    peak_mb: float
    timed_out: bool


#: Runs in a fresh interpreter: forks btnav under the memory cap, kills it at the timeout, and writes its
#: exit status, seconds and peak RSS (``wait4``; a forked child starts from this small process's memory).
_RUNNER = r"""
import json, os, resource, signal, sys, time
folder, cap, timeout_s, out, args = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4], sys.argv[5:]
start = time.perf_counter()
pid = os.fork()
if pid == 0:
    os.chdir(folder)
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null, 0)
    os.dup2(null, 1)
    os.dup2(os.open(out + ".stderr", os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644), 2)
    os.execv(sys.executable, [sys.executable, "-m", "btnav", *args])
signal.signal(signal.SIGALRM, lambda *_: os.kill(pid, signal.SIGKILL))
signal.setitimer(signal.ITIMER_REAL, timeout_s)
_, status, usage = os.wait4(pid, 0)
signal.setitimer(signal.ITIMER_REAL, 0)
seconds = time.perf_counter() - start
json.dump({"rc": os.waitstatus_to_exitcode(status), "seconds": seconds, "kb": usage.ru_maxrss}, open(out, "w"))
"""


def probe(
    case: Hostile, folder: Path, *, timeout_s: float = 60.0, memory_mb: int = MEMORY_CAP_MB, repo: Path = REPO
) -> Probe:
    """Run btnav (from ``repo``) on ``case`` in ``folder`` (its files already built) under ``memory_mb`` of
    address space (``ulimit -v``), killed after ``timeout_s`` (a hang), measuring its own peak RSS."""
    out = folder / f".{case.name}.probe"
    env = {**os.environ, "PYTHONPATH": str(repo), **dict(case.env)}
    cap = str(memory_mb * 1024 * 1024)
    subprocess.run(  # noqa: S603 - our own interpreter
        [sys.executable, "-c", _RUNNER, str(folder), cap, str(timeout_s), str(out), *case.args],
        env=env,
        check=True,
        timeout=timeout_s + 30,
    )
    result = json.loads(out.read_text())
    killed = result["rc"] == -signal.SIGKILL
    return Probe(
        rc=None if killed else result["rc"],
        stderr=Path(f"{out}.stderr").read_text(errors="replace").strip(),
        seconds=result["seconds"],
        peak_mb=result["kb"] / 1024,
        timed_out=killed,
    )


@contextmanager
def no_hang(seconds: float = 10.0) -> Iterator[None]:
    """Fail (rather than hang the suite) when the block blocks longer than ``seconds``, e.g. on a FIFO."""

    def expire(signum: int, frame: object) -> None:
        raise TimeoutError(f"blocked for over {seconds:g} s (a FIFO opened for reading?)")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# --- builders -----------------------------------------------------------------------------------------


def _write(name: str, text: str) -> Callable[[Path], None]:
    def build(folder: Path) -> None:
        (folder / name).write_text(text, encoding="utf-8")

    return build


def _both(*builds: Callable[[Path], None]) -> Callable[[Path], None]:
    def build(folder: Path) -> None:
        for b in builds:
            b(folder)

    return build


def _fifo(name: str) -> Callable[[Path], None]:
    def build(folder: Path) -> None:
        if not (folder / name).exists():
            os.mkfifo(folder / name)

    return build


def _flat_list(name: str, megabytes: int) -> Callable[[Path], None]:
    def build(folder: Path) -> None:
        with open(folder / name, "w") as f:
            f.write("junk: [" + ",".join(["0"] * (megabytes * 500_000)) + "]\n")

    return build


def _grid_aliases(copies: int, width: int) -> str:
    row = "[" + ", ".join(["0"] * width) + "]"
    return GRID_MISSION.format(grid=f"[&r {row}" + ", *r" * copies + "]")


def alias_bomb(levels: int, width: int = 9) -> str:
    """A "billion laughs" file: ``width ** levels`` leaves from a few hundred bytes."""
    lines = [f"a0: &a0 [{', '.join(['lol'] * width)}]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


def _map_file_mission(target: str) -> Callable[[Path], None]:
    return _write(
        "m.yaml",
        PAPER.replace(PAPER[PAPER.index("  grid: |") : PAPER.index("keypoints:")], f"  file: {json.dumps(target)}\n"),
    )


def _trace_lines(name: str, header: dict[str, object], lines: list[str]) -> Callable[[Path], None]:
    def build(folder: Path) -> None:
        head = {"type": "header", "format": "btnav-trace-2", "digest": "x", "seed": 0, "hz": 20.0, "driver": "sim"}
        (folder / name).write_text("\n".join([json.dumps({**head, **header}), *lines]) + "\n")

    return build


_MISSION = _write("m.yaml", PAPER)
_BIG_GRID = "|\n" + ("    " + "." * 2000 + "\n") * 2000

CASES = [
    Hostile("mission-fifo", _fifo("f.yaml"), ("check", "f.yaml"), "is a FIFO"),
    Hostile("mission-dev-zero", lambda _: None, ("check", "/dev/zero"), "is a device"),
    Hostile("mission-dev-urandom", lambda _: None, ("check", "/dev/urandom"), "is a device"),
    Hostile("map-file-fifo", _both(_map_file_mission("map.txt"), _fifo("map.txt")), ("check", "m.yaml"), "is a FIFO"),
    Hostile(
        "map-file-dev-zero-anywhere",
        _map_file_mission("/dev/zero"),
        ("check", "m.yaml"),
        "is a device",
        env=(("BTNAV_MAP_ANYWHERE", "1"),),
    ),
    Hostile("map-file-outside", _map_file_mission("/etc/passwd"), ("check", "m.yaml"), "outside the mission's folder"),
    Hostile("scenario-fifo", _both(_MISSION, _fifo("s.yaml")), ("run", "m.yaml", "--scenario", "s.yaml"), "is a FIFO"),
    Hostile(
        "scenario-world-fifo",
        _both(_MISSION, _write("s.yaml", "world: {file: w.txt}\n"), _fifo("w.txt")),
        ("run", "m.yaml", "--scenario", "s.yaml"),
        "is a FIFO",
    ),
    Hostile("list-16mb", _flat_list("flat.yaml", 16), ("check", "flat.yaml"), "more than 250000 values"),
    Hostile(
        "scenario-walk-1m-cells",
        _both(
            _MISSION,
            _write(
                "s.yaml", "obstacles:\n  - {walk: [" + ", ".join(["[9, 0]", "[8, 0]"] * 500_000) + "], step_s: 1}\n"
            ),
        ),
        ("run", "m.yaml", "--scenario", "s.yaml"),
        "more than 250000 values",
    ),
    Hostile(
        "grid-rows-500k-aliases",
        _write("m.yaml", _grid_aliases(500_000, 1000)),
        ("check", "m.yaml"),
        "more than 250000 values",
    ),
    Hostile(
        "grid-rows-5k-aliases",
        _write("m.yaml", _grid_aliases(5000, 1000)),
        ("check", "m.yaml"),
        "aliases (*name) expand",
    ),
    Hostile("alias-bomb-10-deep", _write("m.yaml", alias_bomb(10)), ("check", "m.yaml"), "aliases (*name) expand"),
    Hostile("nesting-100k", _write("m.yaml", "name: " + "[" * 100_000 + "\n"), ("check", "m.yaml"), "nest"),
    Hostile(
        "comments-30mb",
        _write("m.yaml", PAPER + ("# " + "x" * 1000 + "\n") * 30_000),
        ("check", "m.yaml"),
        "",
        rc=0,
        slow=True,
    ),
    Hostile(
        "grid-2000x2000",
        _write("m.yaml", GRID_MISSION.format(grid=_BIG_GRID)),
        ("check", "m.yaml"),
        "",
        rc=0,
        slow=True,
    ),
    Hostile("trace-dev-zero", _MISSION, ("replay", "/dev/zero"), "is a device"),
    Hostile("trace-dev-urandom", _MISSION, ("replay", "/dev/urandom"), "is a device"),
    Hostile("trace-fifo", _fifo("t.jsonl"), ("replay", "t.jsonl"), "is a FIFO"),
    Hostile("map-trace-fifo", _both(_MISSION, _fifo("t.jsonl")), ("map", "m.yaml", "--trace", "t.jsonl"), "is a FIFO"),
    Hostile(
        "trace-header-mission-fifo",
        _both(_fifo("f.yaml"), _trace_lines("t.jsonl", {"mission": "f.yaml"}, [])),
        ("replay", "t.jsonl"),
        "not a readable btnav mission",
    ),
    Hostile(
        "trace-header-mission-dev-zero",
        _trace_lines("t.jsonl", {"mission": "/dev/zero"}, []),
        ("replay", "t.jsonl"),
        "not a readable btnav mission",
    ),
    Hostile(
        "trace-one-long-line",
        _write("t.jsonl", "0" * (3 << 20)),
        ("replay", "t.jsonl"),
        "a line longer than",
    ),
    Hostile(
        "state-fifo-resume",
        _both(_MISSION, _fifo("s.json")),
        ("run", "m.yaml", "--state", "s.json", "--resume"),
        "FIFO",
    ),
    Hostile("state-dev-zero-resume", _MISSION, ("run", "m.yaml", "--state", "/dev/zero", "--resume"), "device"),
    Hostile(
        "trace-target-fifo", _both(_MISSION, _fifo("out.jsonl")), ("run", "m.yaml", "--trace", "out.jsonl"), "FIFO"
    ),
]
