"""Tick cost and simulated speed: the tree alone, the whole tick, 5 vs 100 key points, peak memory.

Run: .venv/bin/python -m bench.ticks. Ratios in one run; nothing here is asserted.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

import numpy as np

from btnav import blackboard as bb
from btnav.drivers.sim import build_sim_drivers
from btnav.formats.mission import Bearings, Mission, load_mission
from btnav.planning.grid import Grid
from btnav.runner.loop import Runner
from btnav.trees.mission import create_mission_tree


def open_mission(n_keypoints: int, size: int = 60, seed: int = 0) -> Mission:
    """An open size x size floor with ``n_keypoints`` key points, for tick-cost comparisons."""
    rng = np.random.default_rng(seed)
    cells = rng.choice(size * size, size=n_keypoints, replace=False)
    keypoints = {f"k{i}": (int(c // size), int(c % size)) for i, c in enumerate(cells)}
    keypoints = {"home": keypoints.pop("k0"), **keypoints}
    return Mission(
        name=f"open-{n_keypoints}",
        grid=Grid(np.zeros((size, size), dtype=bool)),
        cell_size_cm=60.96,
        keypoints=keypoints,
        start="home",
        start_facing="forward",
        bearings=Bearings(forward=0, right=90, backward=180, left=270),
    )


def tree_tick_us(mission: Mission, ticks: int = 3000) -> tuple[float, float]:
    """Median µs of root.tick_once() and of py_trees' BehaviourTree.tick() over a driven mission."""
    drivers = build_sim_drivers(mission, seed=1)
    runner = Runner(mission, drivers)
    samples = []
    original = runner.root.tick_once

    def timed() -> None:
        t = time.perf_counter_ns()
        original()
        samples.append(time.perf_counter_ns() - t)

    runner.root.tick_once = timed  # type: ignore[method-assign]
    runner.max_time_s = ticks / 20
    runner.run()
    import py_trees

    bb.reset(mission)
    root = create_mission_tree(mission)
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup()
    full = []
    for _ in range(300):
        t = time.perf_counter_ns()
        tree.tick()
        full.append(time.perf_counter_ns() - t)
    return statistics.median(samples) / 1000, statistics.median(full) / 1000


def whole_tick_us(mission: Mission) -> tuple[float, float, float, float, float]:
    """Median, 99th percentile and worst µs per whole tick (sensors + tree + motors + trace + the
    simulator's step), simulated seconds, wall seconds."""
    import os
    import tempfile

    from btnav.formats.trace import TraceWriter
    from btnav.runner.loop import trace_header

    drivers = build_sim_drivers(mission, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        trace = TraceWriter.create(os.path.join(tmp, "t.jsonl"), trace_header(mission, None, 1, 20.0, "sim"))
        stamps: list[int] = []
        runner = Runner(mission, drivers, trace=trace, on_tick=lambda view: stamps.append(time.perf_counter_ns()))
        t = time.perf_counter()
        result = runner.run()
        wall = time.perf_counter() - t
    gaps = sorted(b - a for a, b in zip(stamps, stamps[1:]))
    p99 = gaps[int(0.99 * (len(gaps) - 1))]
    return statistics.median(gaps) / 1000, p99 / 1000, gaps[-1] / 1000, result.time_s, wall


def main() -> None:
    print("## Tick cost (bench/ticks.py)\n")
    print("| case | tree tick_once median µs | BehaviourTree.tick() median µs |")
    print("|---|---|---|")
    costs = {}
    for n in (5, 100):
        once, full = tree_tick_us(open_mission(n))
        costs[n] = once
        print(f"| {n} key points | {once:.1f} | {full:.1f} |")
    print(f"\nratio 100 / 5 key points (tick_once): {costs[100] / costs[5]:.2f}\n")
    print(
        "| mission | whole tick µs median / p99 / worst (with trace) | simulated s | wall s | faster than real time |"
    )
    print("|---|---|---|---|---|")
    for mission in (load_mission("missions/warehouse.yaml"), open_mission(5), open_mission(100)):
        us, p99, worst, sim_s, wall = whole_tick_us(mission)
        print(
            f"| {mission.name} | {us:.1f} / {p99:.0f} / {worst:.0f} | {sim_s:.0f} | {wall:.2f} | {sim_s / wall:.0f}x |"
        )
    child = subprocess.run(
        [
            sys.executable,
            "-c",
            "import resource,subprocess,sys;"
            "subprocess.run([sys.executable,'-m','btnav','run','missions/warehouse.yaml'],"
            "stdout=subprocess.DEVNULL);"
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)",
        ],
        capture_output=True,
        text=True,
    )
    print(f"\n`btnav run missions/warehouse.yaml` peak RSS: {int(child.stdout.strip()) / 1024:.0f} MB")


if __name__ == "__main__":
    main()
