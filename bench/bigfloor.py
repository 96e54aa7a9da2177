"""Big floors for the planner's time and memory (issue 15).

``python -m bench.bigfloor -o big.yaml [--size 1000] [--points 200] [--rooms 50]`` writes one mission: a
SIZE x SIZE floor with POINTS seeded key points, open (the red team's repro) or of square rooms joined by
doors, where the shortest ways bend. ``python -m bench.bigfloor`` (no -o) plans each floor of ``FLOORS``
with ``btnav plan FILE --json`` in a child process and prints its wall time and peak memory (the child's
own rusage) beside the figures measured before the planner's memory was bounded.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from btnav.planning.grid import Grid

#: (size, key points, room side or 0 for open) of each benched floor.
FLOORS = [(1000, 200, 0), (1000, 200, 50), (2000, 300, 0), (2000, 300, 50), (2000, 1000, 0)]
#: Before (commit 3563797, one int32 field per key point, all at once), same command and machine:
#: seconds, peak MB and tour cells; None where not measured.
BEFORE = {
    (1000, 200, 0): (9.0, 838, 13642),
    (1000, 200, 50): (7.1, 843, 15324),
    (2000, 300, 0): (34.8, 4693, 31606),
}


def floor(size: int, rooms: int) -> np.ndarray:
    """A size x size blocked mask: open, or walls every ``rooms`` cells with a door in every wall segment."""
    blocked = np.zeros((size, size), dtype=bool)
    if rooms:
        blocked[rooms::rooms, :] = True
        blocked[:, rooms::rooms] = True
        doors = np.arange(rooms // 2, size, rooms)
        for wall in range(rooms, size, rooms):
            blocked[wall, doors] = False
            blocked[doors, wall] = False
    return blocked


def mission_text(size: int, points: int, seed: int, rooms: int = 0) -> str:
    """The mission YAML: the floor as a block grid, home and p001.. on distinct free cells."""
    blocked = floor(size, rooms)
    rng = np.random.default_rng(seed)
    free = np.flatnonzero(~blocked.ravel())
    cells = rng.choice(free, size=points, replace=False)
    lines = [f"name: floor-{size}-{points}", "map:", "  cell_size_cm: 60.96", "  grid: |"]
    lines += [f"    {row}" for row in Grid(blocked).to_rows()]
    lines.append("keypoints:")
    for i, flat in enumerate(cells):
        name = "home" if i == 0 else f"p{i:03d}"
        lines.append(f"  {name}: [{flat // size}, {flat % size}]")
    lines += ["start: home", "bearings: {forward: 0, right: 90, backward: 180, left: 270}", ""]
    return "\n".join(lines)


def bench() -> None:
    """Plan every floor of FLOORS in a child process; print a markdown table of time and peak memory."""
    print("## Big floors: `btnav plan FILE --json` in a child process\n")
    print("| floor | key points | s | peak MB | tour cells | before: s | before: peak MB |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for size, points, rooms in FLOORS:
            path = Path(folder) / f"floor-{size}-{points}-{rooms}.yaml"
            path.write_text(mission_text(size, points, 0, rooms))
            seconds, peak_mb, out = _measured([sys.executable, "-m", "btnav", "plan", str(path), "--json"])
            length = json.loads(out)["length"]
            was_s, was_mb, was_length = BEFORE.get((size, points, rooms), (None, None, None))
            assert was_length in (None, length), f"the tour changed: {length} cells, {was_length} before"
            kind = f"{size} x {size} " + (f"rooms of {rooms}" if rooms else "open")
            print(
                f"| {kind} | {points} | {seconds:.1f} | {peak_mb:.0f} | {length} | "
                f"{'-' if was_s is None else was_s} | {'-' if was_mb is None else was_mb} |"
            )
    print()


def _measured(command: list[str]) -> tuple[float, float, str]:
    """Wall seconds, peak resident MB and standard output of one child process."""
    began = time.perf_counter()
    child = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    out = child.stdout.read() if child.stdout else ""
    _, status, usage = os.wait4(child.pid, 0)
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode:
        raise RuntimeError(f"{' '.join(command)} exited {child.returncode}")
    return time.perf_counter() - began, usage.ru_maxrss / 1024, out


def main() -> None:
    if len(sys.argv) == 1:
        bench()
        return
    parser = argparse.ArgumentParser(prog="python -m bench.bigfloor", description=__doc__)
    parser.add_argument("--size", type=int, default=1000, help="cells along each side (default 1000)")
    parser.add_argument("--points", type=int, default=200, help="key points, home included (default 200)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the key points (default 0)")
    parser.add_argument("--rooms", type=int, default=0, help="room side in cells; 0 for an open floor (default)")
    parser.add_argument("-o", "--output", type=Path, required=True, help="the mission file to write")
    args = parser.parse_args()
    args.output.write_text(mission_text(args.size, args.points, args.seed, args.rooms))


if __name__ == "__main__":
    main()
