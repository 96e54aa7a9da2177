"""Tick cost and simulated speed: the tree alone, the whole tick, 5 vs 100 key points, replans of 100 key
points (the worst tick), peak memory.

Run: .venv/bin/python -m bench.ticks. Ratios in one run; nothing here is asserted. ``--replans`` runs only
the replan-heavy case (30 s of it in real time).
"""

from __future__ import annotations

import dataclasses
import statistics
import subprocess
import sys
import time

import numpy as np

from btnav import blackboard as bb
from btnav.behaviours.obstacles import modelled_replan_s
from btnav.drivers.clock import PacedClock
from btnav.drivers.sim import build_sim_drivers
from btnav.formats.mission import Bearings, BehaviourConfig, Mission, load_mission
from btnav.formats.scenario import Scenario
from btnav.planning.grid import Grid
from btnav.planning.route import replan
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


def timed_ticks(runner: Runner) -> list[int]:
    """The list that will hold the wall ns of each of the runner's ``root.tick_once()`` calls."""
    samples: list[int] = []
    original = runner.root.tick_once

    def timed() -> None:
        t = time.perf_counter_ns()
        original()
        samples.append(time.perf_counter_ns() - t)

    runner.root.tick_once = timed  # type: ignore[method-assign]
    return samples


def tree_tick_us(mission: Mission, ticks: int = 3000) -> tuple[float, float]:
    """Median µs of root.tick_once() and of py_trees' BehaviourTree.tick() over a driven mission."""
    drivers = build_sim_drivers(mission, seed=1)
    runner = Runner(mission, drivers)
    samples = timed_ticks(runner)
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


def replan_case(n_keypoints: int = 100, size: int = 60, seed: int = 0) -> tuple[Mission, Scenario]:
    """An open floor of ``n_keypoints`` whose true world hides a cell in twenty (the map does not know
    them): the robot keeps meeting them, waits 1 s, looks around and replans all the key points left."""
    mission = dataclasses.replace(open_mission(n_keypoints, size, seed), behaviour=BehaviourConfig(obstacle_wait_s=1.0))
    hidden = np.random.default_rng(seed + 1).random((size, size)) < 0.05
    for cell in mission.keypoints.values():
        hidden[cell] = False
    return mission, Scenario(world=Grid(hidden))


def replan_ticks(mission: Mission, scenario: Scenario, *, real_time: bool, mission_s: float) -> dict[str, float]:
    """Wall µs of each ``root.tick_once()`` over ``mission_s`` of the replan case: simulated (answers at
    the modelled time; the tick that takes one waits for the worker) or paced to the wall clock with
    answers taken when the worker is done, as on a robot."""
    drivers = build_sim_drivers(mission, scenario, seed=1)
    if real_time:
        drivers.clock = PacedClock(drivers.clock, 1.0)
    runner = Runner(mission, drivers, max_time_s=mission_s, wall_clock_answers=real_time)
    samples = timed_ticks(runner)
    result = runner.run()
    gaps = sorted(samples)
    return {
        "median": statistics.median(gaps) / 1000,
        "p99": gaps[int(0.99 * (len(gaps) - 1))] / 1000,
        "worst": gaps[-1] / 1000,
        "replans": result.replans,
    }


def replan_s(mission: Mission) -> float:
    """Wall seconds of one replan of every key point from home (the work Replan hands its worker)."""
    t = time.perf_counter()
    replan(mission.grid, [], mission.start_cell, mission.keypoints, mission.start, method=mission.planner.tsp)
    return time.perf_counter() - t


def replan_table() -> None:
    mission, scenario = replan_case()
    print("\n| replans of 100 key points (60 x 60, hidden cells) | tick_once median µs | p99 µs | worst ms | replans |")
    print("|---|---|---|---|---|")
    for label, real_time, mission_s in (
        ("simulated, 120 s", False, 120.0),
        ("paced to the wall clock, 30 s", True, 30.0),
    ):
        row = replan_ticks(mission, scenario, real_time=real_time, mission_s=mission_s)
        print(f"| {label} | {row['median']:.0f} | {row['p99']:.0f} | {row['worst'] / 1000:.1f} | {row['replans']} |")
    measured = min(replan_s(mission) for _ in range(3))
    modelled = modelled_replan_s(len(mission.keypoints), mission.grid.free_cells)
    print(f"\none replan of 100 key points: {measured * 1000:.0f} ms measured, {modelled * 1000:.0f} ms modelled")


def main() -> None:
    if "--replans" in sys.argv:
        replan_table()
        return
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
    replan_table()


if __name__ == "__main__":
    main()
