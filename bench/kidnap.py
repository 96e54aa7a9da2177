"""Kidnaps on the simulator: the robot carried to a neighbouring cell while it stands, on the small shipped
missions; how many runs truly succeed, fail with a reason, falsely succeed, or collide.

Run: .venv/bin/python -m bench.kidnap [--profile NAME ...] [--kidnaps N]
"""

from __future__ import annotations

import argparse
import math
import random
import tempfile
from collections import Counter
from pathlib import Path

from btnav import api

ROOT = Path(__file__).resolve().parent.parent
MISSIONS = ("paper", "restaurant", "mall")


def outcome(result: api.RunResult) -> str:
    """true, named (a failure with its reason), false (a key point believed and not truly visited), collision."""
    truth = result.truth or {}
    if result.collisions:
        return "collision"
    if result.status == "success":
        return "true"
    return "false" if len(result.visited) > len(truth.get("visited", [])) else "named"


def first_stand(path: Path, tmp: Path, seed: int, after_s: float) -> tuple[float, tuple[int, int]]:
    """When the robot first stands still from ``after_s`` on (a tick that commands a stop after one that
    did, the true pose unchanged) and the cell it truly stands in: where the kidnap carries it from, so
    that it is carried one cell, as the issue asks (it drives on from where it was at ``after_s``)."""
    last: list[tuple[float, list[float]]] = []  # the tick before: (time, true pose)
    stand: list[tuple[float, tuple[int, int]]] = []

    def on_tick(view: api.TickView) -> None:
        pose = view.true_pose or [0.0, 0.0, 0.0]
        if not stand and last and last[0][0] >= after_s and view.motion.action == "stop" and last[0][1] == pose:
            stand.append((last[0][0], (math.floor(pose[0] + 0.5), math.floor(pose[1] + 0.5))))
        last[:] = [(view.now_s, pose)]

    api.run_mission(
        path,
        scenario=tmp / "robot.yaml",
        seed=seed,
        state=tmp / "a.json",
        restart=True,
        on_tick=on_tick,
        should_stop=lambda: "stood" if stand else None,
    )
    if not stand:
        raise SystemExit(f"{path.name}, seed {seed}: the robot never stood still after {after_s:g} s")
    return stand[0]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.kidnap", description=__doc__.splitlines()[0])
    parser.add_argument("--profile", action="append", help="robot profiles (default ideal and paper-robot)")
    parser.add_argument("--kidnaps", type=int, default=5, help="kidnaps per mission and profile (default 5)")
    args = parser.parse_args(argv)
    profiles = args.profile or ["ideal", "paper-robot"]
    tmp = Path(tempfile.mkdtemp())
    tally: Counter[str] = Counter()
    print("| mission | robot | at s | from | to | outcome | reason |\n|---|---|---|---|---|---|---|")
    for name in MISSIONS:
        path = ROOT / "missions" / f"{name}.yaml"
        grid = api.load_mission(path).grid
        rng = random.Random(name)
        for profile in profiles:
            text = (ROOT / "missions" / "scenarios" / f"{profile}.yaml").read_text()
            for k in range(args.kidnaps):
                at_s, seed = 6.0 + 11.0 * k, k + 1
                (tmp / "robot.yaml").write_text(text)
                at_s, cell = first_stand(path, tmp, seed, at_s)
                near = [(cell[0] + dr, cell[1] + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))]
                to = rng.choice([c for c in near if grid.in_bounds(c) and grid.is_free(c)])
                kidnap = f"\nfaults:\n  - {{kind: kidnap, at_s: {at_s}, cell: [{to[0]}, {to[1]}]}}\n"
                (tmp / "kidnap.yaml").write_text(text + kidnap)
                result = api.run_mission(
                    path, scenario=tmp / "kidnap.yaml", seed=seed, state=tmp / "b.json", restart=True
                )
                kind = outcome(result)
                tally[kind] += 1
                print(f"| {name} | {profile} | {at_s:g} | {cell} | {to} | {kind} | {(result.reason or '')[:80]} |")
    print("\n" + ", ".join(f"{k}: {tally[k]}" for k in ("true", "named", "false", "collision")))


if __name__ == "__main__":
    main()
