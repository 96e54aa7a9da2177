"""Localization offline: record simulated runs, feed their frames to a filter, compare with the truth.

Run: .venv/bin/python -m bench.localization [--seeds 3] [--filters pf,hist] [--only NAME] [--cache DIR]

Each case is a shipped mission on a scenario (compass bias and noise, encoder slip, drift, people,
dropouts), driven by the engine as it stands, with its trace recorded once into ``--cache``
(``btnav run MISSION --scenario S --seed N --trace T.jsonl`` in-process). The filters then read only what
the robot read (time, ticks, heading, range) and are judged against the simulator's true pose of every
tick. Two robustness cases move the true robot: ``kidnap`` (one cell while it stands, after 20 s) and
``wrong-start`` (the robot starts one cell away from where the mission says). Prints markdown tables:
pose error (cm) and heading error (deg) over all ticks, update cost (µs) and the range table's memory.
Nothing here is asserted.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from btnav.drivers.sim.world import RANGE_MAX_CM, build_sim_drivers
from btnav.formats.mission import Mission, load_mission
from btnav.formats.scenario import Scenario, SimRobotConfig, load_scenario
from btnav.formats.trace import TraceWriter
from btnav.localization.estimate import Localizer
from btnav.localization.histogram import HistogramFilter
from btnav.localization.params import LocalizationParams
from btnav.localization.particles import ParticleFilter
from btnav.motion import STOP
from btnav.planning.grid import CLOCKWISE, DIRECTIONS
from btnav.planning.raycast import cone_distance, cone_offsets
from btnav.runner.loop import Runner, trace_header

REPO = Path(__file__).resolve().parents[1]
MISSIONS = REPO / "missions"
#: The robot relocalises when the fit stays below this for this many ticks (a second at 20 Hz).
RELOCALISE_FIT = 0.5
RELOCALISE_TICKS = 20
#: Longest simulated run recorded (today's engine wanders for the whole mission timeout once lost).
MAX_TIME_S = 600.0


@dataclass(frozen=True)
class Profile:
    """A scenario: the simulated robot's imperfections, and whether people walk (the mission's crowd file)."""

    name: str
    robot: dict[str, float]
    crowd: bool = False


PROFILES = [
    Profile("ideal", {}),
    Profile("bias-1.5", {"compass_bias_deg": 1.5}),
    Profile("bias-4", {"compass_bias_deg": -4.0, "compass_noise_deg": 1.0}),
    Profile("slip-5%", {"encoder_slip": 0.05}),
    Profile("drift-13", {"drift_cm_per_m": 13.0}),
    Profile("noisy", {"compass_noise_deg": 1.0, "compass_bias_deg": 0.5, "range_noise_cm": 3.0, "range_dropout": 0.1}),
    Profile(
        "paper-like",
        {
            "compass_bias_deg": 2.0,
            "compass_noise_deg": 1.5,
            "encoder_slip": 0.05,
            "drift_cm_per_m": 13.0,
            "range_noise_cm": 2.0,
            "range_dropout": 0.05,
        },
    ),
    Profile("crowd", {"compass_bias_deg": 1.0, "encoder_slip": 0.03}, crowd=True),
]
MISSION_FILES = ["paper.yaml", "restaurant.yaml", "mall.yaml", "warehouse.yaml"]


@dataclass
class Case:
    """One recorded run to localize in."""

    name: str
    mission: Mission
    trace: Path
    start: tuple[int, int]
    facing: str
    kind: str = "track"  # track | kidnap | wrong-start


@dataclass
class Score:
    """What one filter did on one case."""

    errors_cm: list[float] = field(default_factory=list)
    heading_errors: list[float] = field(default_factory=list)
    costs_us: list[float] = field(default_factory=list)
    sds: list[float] = field(default_factory=list)
    recovered_s: float | None = None
    table_mb: float = 0.0
    spreads: int = 0


# --- recording ---------------------------------------------------------------------------------------


class _KidnapClock:
    """The simulator's clock, which moves the true robot one free cell aside the first time it stands
    still after ``at_s`` (what issue 12's ``kidnap`` fault will do)."""

    def __init__(self, inner: Any, world: Any, at_s: float) -> None:
        self.inner, self.world, self.at_s, self.done = inner, world, at_s, False

    def now_s(self) -> float:
        return self.inner.now_s()

    def wait_until(self, t_s: float) -> None:
        self.inner.wait_until(t_s)
        w = self.world
        if self.done or w.now_s() < self.at_s or w.motion != STOP:
            return
        r, c = w.cell()
        for d in CLOCKWISE:
            dr, dc = DIRECTIONS[d]
            if not w.is_blocked((r + dr, c + dc)):
                cs = w.mission.cell_size_cm
                w._x += dc * cs  # noqa: SLF001 - the bench plays the kidnapper
                w._y += dr * cs  # noqa: SLF001
                w._row, w._col = r + dr, c + dc  # noqa: SLF001
                self.done = True
                return


def _scenario(mission_file: str, profile: Profile) -> tuple[Scenario, str | None]:
    mission = load_mission(MISSIONS / mission_file)
    crowd = MISSIONS / "scenarios" / "mall-crowd.yaml"
    base = load_scenario(crowd, mission) if profile.crowd and mission_file == "mall.yaml" else Scenario()
    robot = SimRobotConfig(**profile.robot)
    return Scenario(world=base.world, robot=robot, obstacles=base.obstacles, faults=base.faults), None


def record(cache: Path, mission_file: str, profile: Profile, seed: int, kind: str = "track") -> Case:
    """The case's trace, recorded into ``cache`` unless it is there already."""
    mission = load_mission(MISSIONS / mission_file)
    name = f"{Path(mission_file).stem}/{profile.name}/s{seed}" + ("" if kind == "track" else f"/{kind}")
    path = cache / (name.replace("/", "_") + ".jsonl")
    start, facing = mission.start_cell, mission.start_facing
    truth_start = start
    if kind == "wrong-start":
        for d in CLOCKWISE:
            dr, dc = DIRECTIONS[d]
            cell = (start[0] + dr, start[1] + dc)
            if mission.grid.in_bounds(cell) and mission.grid.is_free(cell):
                truth_start = cell
                break
    if not path.exists():
        scenario, _ = _scenario(mission_file, profile)
        drivers = build_sim_drivers(mission, scenario, seed, start_cell=truth_start)
        if kind == "kidnap":
            drivers.clock = _KidnapClock(drivers.clock, drivers.world, 20.0)
        cache.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".part")
        trace = TraceWriter(tmp, trace_header(mission, None, seed, 20.0, "sim"))
        Runner(mission, drivers, trace=trace, max_time_s=MAX_TIME_S).run()
        tmp.rename(path)
    return Case(name, mission, path, start, facing, kind)


def frames(path: Path) -> Iterator[dict[str, Any]]:
    """The tick records of a trace, in order."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            rec = json.loads(line)
            if rec.get("type") == "tick":
                yield rec


def true_pose_cells(rec: dict[str, Any], cell_cm: float) -> tuple[float, float, float] | None:
    """(row, col, theta) of the truth in cell units, from either trace format."""
    if rec.get("true_pose") is not None:
        r, c, th = rec["true_pose"]
        return float(r), float(c), float(th)
    if rec.get("pose") is not None:
        x, y, th = rec["pose"]
        return y / cell_cm - 0.5, x / cell_cm - 0.5, float(th)
    return None


# --- scoring -----------------------------------------------------------------------------------------


#: Parameter overrides from ``--set section.name=value`` (e.g. ``filter.n_min=300``).
OVERRIDES: dict[str, dict[str, float]] = {}


def params() -> LocalizationParams:
    """The default parameters with the command line's overrides."""
    p = LocalizationParams()
    return replace(p, **{sec: replace(getattr(p, sec), **vals) for sec, vals in OVERRIDES.items()})


def make_pf(mission: Mission, seed: int = 0, **kw: Any) -> ParticleFilter:
    """The particle filter for a mission, with the bench's overrides."""
    kw.setdefault("params", params())
    return ParticleFilter(
        mission.grid.blocked,
        mission.cell_size_cm,
        [mission.bearings.forward, mission.bearings.right, mission.bearings.backward, mission.bearings.left],
        mission.ticks_per_cell / mission.cell_size_cm,
        cone_deg=mission.robot.ultrasonic_cone_deg,
        seed=seed,
        **kw,
    )


def make_hist(mission: Mission, **kw: Any) -> HistogramFilter:
    """The histogram filter for a mission, with the bench's overrides."""
    kw.setdefault("params", params())
    return HistogramFilter(
        mission.grid.blocked,
        mission.cell_size_cm,
        [mission.bearings.forward, mission.bearings.right, mission.bearings.backward, mission.bearings.left],
        mission.ticks_per_cell / mission.cell_size_cm,
        cone_deg=mission.robot.ultrasonic_cone_deg,
        **kw,
    )


FILTERS: dict[str, Callable[[Mission], Localizer]] = {
    "pf": make_pf,
    "hist": make_hist,
    "hist3": lambda m: make_hist(m, window_cells=3, layers=5, step_deg=2.0),
}


class NothingInRange:
    """Today's simulator reports "nothing within 400 cm" as no echo (None), as a broken sensor would; the
    HC-SR04 through gpiozero (and issue 12's simulator) report it as the longest range. This turns a None
    whose true cone (static map, true pose) reaches nothing within the sensor's reach into that reach."""

    def __init__(self, mission: Mission) -> None:
        g = mission.grid
        self.args = (g.blocked.ravel().tolist(), g.rows, g.cols, mission.cell_size_cm)
        self.rays = cone_offsets(mission.robot.ultrasonic_cone_deg, mission.cell_size_cm, RANGE_MAX_CM)

    def __call__(self, rec: dict[str, Any]) -> float | None:
        if rec.get("range") is not None or rec.get("pose") is None:
            return rec.get("range")
        x, y, th = rec["pose"]
        d = cone_distance(*self.args, x, y, th, self.rays, RANGE_MAX_CM)
        return RANGE_MAX_CM if d == math.inf else None


def score(case: Case, build: Callable[[Mission], Any]) -> Score:
    """Run one filter over one case's frames."""
    cs = case.mission.cell_size_cm
    reading = NothingInRange(case.mission)
    f = build(case.mission)
    theta0 = 90.0 * CLOCKWISE.index(case.facing)
    f.reset(float(case.start[0]), float(case.start[1]), theta0)
    out = Score()
    lost_at: float | None = None
    low = 0
    for rec in frames(case.trace):
        ticks = tuple(rec["ticks"]) if rec.get("ticks") is not None else None
        range_cm = reading(rec)
        t0 = time.thread_time_ns()
        f.update(rec["t"], ticks, rec.get("heading"), range_cm)
        est = f.estimate()
        low = low + 1 if est.fit < RELOCALISE_FIT else 0
        if low >= RELOCALISE_TICKS:  # what the robot's Relocalise does, less the sweep it turns
            f.spread()
            low = 0
            out.spreads += 1
        out.costs_us.append((time.thread_time_ns() - t0) / 1000)
        truth = true_pose_cells(rec, cs)
        if truth is None:
            continue
        err = math.hypot(est.row - truth[0], est.col - truth[1]) * cs
        out.errors_cm.append(err)
        out.heading_errors.append(abs((est.theta_deg - truth[2] + 180.0) % 360.0 - 180.0))
        out.sds.append(est.sd_cm)
        if case.kind != "track":
            if err > 0.5 * cs and lost_at is None:
                lost_at = rec["t"]
            if lost_at is not None and out.recovered_s is None and err < 10.0:
                out.recovered_s = rec["t"] - lost_at
    out.table_mb = f.table.nbytes / 1e6
    return out


def pct(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else math.nan


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--filters", default="pf")
    ap.add_argument("--only", default="", help="only cases whose name contains this")
    ap.add_argument("--cache", type=Path, default=Path("/tmp/btnav-bench-localization"))
    ap.add_argument("--robust", action="store_true", help="also the kidnap and wrong-start cases")
    ap.add_argument("--set", action="append", default=[], help="override a parameter: section.name=value")
    args = ap.parse_args(argv)
    for item in args.set:
        key, value = item.split("=")
        section, name = key.split(".")
        OVERRIDES.setdefault(section, {})[name] = type(getattr(getattr(LocalizationParams(), section), name))(value)
    cases = [
        record(args.cache, m, prof, seed)
        for m in MISSION_FILES
        for prof in PROFILES
        if not prof.crowd or m == "mall.yaml"
        for seed in range(args.seeds)
    ]
    if args.robust:
        cases += [
            record(args.cache, m, PROFILES[6], seed, kind)
            for m in MISSION_FILES
            for kind in ("kidnap", "wrong-start")
            for seed in range(args.seeds)
        ]
    cases = [c for c in cases if args.only in c.name]
    for name in args.filters.split(","):
        build = FILTERS[name]
        print(f"\n## {name}\n")
        print(
            "| case | ticks | err p50 | p90 | p99 | max | head p50 | p99 | sd p50 | µs p50 | p99 | max "
            "| spreads | recovered s |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        every = Score()
        for case in cases:
            s = score(case, build)
            every.errors_cm += s.errors_cm if case.kind == "track" else []
            every.costs_us += s.costs_us
            rec = "" if case.kind == "track" else ("never" if s.recovered_s is None else f"{s.recovered_s:.1f}")
            print(
                f"| {case.name} | {len(s.errors_cm)} | {pct(s.errors_cm, 50):.1f} | {pct(s.errors_cm, 90):.1f} | "
                f"{pct(s.errors_cm, 99):.1f} | {max(s.errors_cm):.1f} | {pct(s.heading_errors, 50):.1f} | "
                f"{pct(s.heading_errors, 99):.1f} | {pct(s.sds, 50):.1f} | {pct(s.costs_us, 50):.0f} | "
                f"{pct(s.costs_us, 99):.0f} | {max(s.costs_us):.0f} | {s.spreads} | {rec} |"
            )
        print(
            f"\n**{name} overall (tracking cases)**: pose error median {pct(every.errors_cm, 50):.1f} cm, "
            f"p99 {pct(every.errors_cm, 99):.1f} cm; update median {pct(every.costs_us, 50):.0f} µs, "
            f"p99 {pct(every.costs_us, 99):.0f} µs, max {max(every.costs_us):.0f} µs; "
            f"{statistics.mean(every.errors_cm):.1f} cm mean"
        )


if __name__ == "__main__":
    main()
