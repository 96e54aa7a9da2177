"""What ``--serve`` costs the tick: without the view, serving with no viewer, with 3 viewers streaming,
and with 3 viewers and no rate limit on captures; then a run paced at real time with 3 viewers.

Run: .venv/bin/python -m bench.view. Figures from one machine and one run; nothing here is asserted.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from collections.abc import Callable

from btnav.drivers.clock import PacedClock
from btnav.drivers.sim import build_sim_drivers
from btnav.formats.mission import load_mission
from btnav.runner.loop import Runner, TickView
from btnav.tools.view import hub as hub_module
from btnav.tools.view.live import LiveView

#: One browser's worth of load, in its own process as a browser is: reads /api/stream to its end (the
#: server closes it after the run's last snapshot) and prints how many snapshots came.
VIEWER = """
import sys, urllib.request
n = 0
with urllib.request.urlopen(sys.argv[1], timeout=120) as res:
    for line in res:
        n += line.startswith(b"data: ")
print(n)
"""


def one_run(
    mission_path: str, serve: bool, viewers: int, realtime_s: float | None = None
) -> tuple[list[int], int, float]:
    """Tick gaps (ns) of one simulated run, the snapshots each viewer got on average, and wall seconds."""
    mission = load_mission(mission_path)
    drivers = build_sim_drivers(mission, seed=1)
    stamps: list[int] = []
    view = LiveView(mission, "127.0.0.1:0") if serve else None
    if view is not None:
        view.server.start()  # quietly: no address printed into the tables
    tail: Callable[[TickView], None] = view.on_tick if view is not None else (lambda v: None)

    def on_tick(v: TickView) -> None:
        stamps.append(time.perf_counter_ns())
        tail(v)

    runner = Runner(mission, drivers, max_time_s=realtime_s, on_tick=on_tick)
    url = f"{view.server.url}api/stream" if view is not None else ""
    readers = [subprocess.Popen([sys.executable, "-c", VIEWER, url], stdout=subprocess.PIPE) for _ in range(viewers)]
    deadline = time.monotonic() + 10
    while view is not None and view.server.streams < viewers and time.monotonic() < deadline:
        time.sleep(0.01)  # every viewer connected before the run starts
    if realtime_s is not None:
        drivers.clock = PacedClock(drivers.clock, 1.0)  # paced from now on
    t = time.perf_counter()
    result = runner.run()
    wall = time.perf_counter() - t
    if view is not None:
        view.finish(result)
    counts = [int(r.communicate(timeout=60)[0]) for r in readers]
    gaps = [b - a for a, b in zip(stamps, stamps[1:])]
    events = int(statistics.mean(counts)) if counts else 0
    return gaps, events, wall


def summary(gaps: list[int]) -> tuple[float, float]:
    """Median and 99th percentile in µs."""
    ordered = sorted(gaps)
    return statistics.median(ordered) / 1000, ordered[int(0.99 * (len(ordered) - 1))] / 1000


def capture_us(mission_path: str) -> tuple[float, float, int]:
    """µs of the hand-over on the loop's thread: a tick with nobody waiting, and a capture (both medians)."""
    mission = load_mission(mission_path)
    hub = hub_module.Hub(mission)
    idle: list[int] = []
    made: list[int] = []

    def on_tick(v: TickView) -> None:
        hub.wanted = v.tick % 2 == 0
        hub._last_wall = -1.0
        t = time.perf_counter_ns()
        hub.on_tick(v)
        (made if v.tick % 2 == 0 else idle).append(time.perf_counter_ns() - t)

    Runner(mission, build_sim_drivers(mission, seed=1), max_time_s=60, on_tick=on_tick).run()
    assert hub.shape is not None
    return statistics.median(idle) / 1000, statistics.median(made) / 1000, len(hub.shape.nodes)


CASES = [
    ("without --serve", False, 0, None),
    ("--serve, no viewer", True, 0, None),
    ("--serve, 3 viewers", True, 3, None),
    ("--serve, 3 viewers, no rate limit", True, 3, 0.0),
]
ROUNDS = 5


def main() -> None:
    print("## The live view and the tick (bench/view.py)\n")
    idle, made, nodes = capture_us("missions/warehouse.yaml")
    print(
        f"The hand-over on the loop's thread (missions/warehouse.yaml, {nodes} nodes): {idle:.2f} µs a tick "
        f"when no viewer waits, {made:.0f} µs for a capture (at most {1 / hub_module.MIN_INTERVAL_S:.0f} a second).\n"
    )
    print(f"Simulator as fast as it goes, {ROUNDS} runs of each case, interleaved (each tick: sensors, tree, motors,")
    print("the view's hand-over; the server's threads turn captures into JSON and stream them to 3 viewer")
    print("processes):\n")
    print("| missions/warehouse.yaml | tick µs median | tick µs mean | tick µs p99 | snapshots per viewer | wall s |")
    print("|---|---|---|---|---|---|")
    runs: dict[str, list[tuple[list[int], int, float]]] = {label: [] for label, *_ in CASES}
    for _ in range(ROUNDS):
        for label, serve, viewers, interval in CASES:
            saved = hub_module.MIN_INTERVAL_S
            if interval is not None:
                hub_module.MIN_INTERVAL_S = interval
            try:
                runs[label].append(one_run("missions/warehouse.yaml", serve, viewers))
            finally:
                hub_module.MIN_INTERVAL_S = saved
    for label, *_ in CASES:
        gaps = [g for run in runs[label] for g in run[0]]
        median = statistics.median(statistics.median(run[0]) for run in runs[label]) / 1000
        p99 = summary(gaps)[1]
        events = statistics.median(r[1] for r in runs[label])
        wall = statistics.median(r[2] for r in runs[label])
        mean = statistics.mean(gaps) / 1000
        print(f"| {label} | {median:.1f} | {mean:.1f} | {p99:.0f} | {events:.0f} | {wall:.2f} |")
    print("\nPaced at real time (20 Hz, 15 s of missions/mall.yaml): the period between ticks\n")
    print("| case | period ms median | period ms p99 | max ms | snapshots per viewer per s |")
    print("|---|---|---|---|---|")
    for label, serve, viewers in (("without --serve", False, 0), ("--serve, 3 viewers", True, 3)):
        gaps, events, wall = one_run("missions/mall.yaml", serve, viewers, realtime_s=15.0)
        median, p99 = summary(gaps)
        print(f"| {label} | {median / 1000:.2f} | {p99 / 1000:.2f} | {max(gaps) / 1e6:.2f} | {events / wall:.1f} |")


if __name__ == "__main__":
    main()
