"""btnav as a library: what the command line itself calls, for scripts of your own.

```python
from btnav import api

mission = api.load_mission("missions/mall.yaml")
route = api.plan(mission)
result = api.run_mission(mission, scenario="missions/scenarios/mall-crowd.yaml", seed=3)
print(result.status, result.visited)
```
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from pathlib import Path

from btnav.drivers import build_drivers
from btnav.errors import UsageError
from btnav.formats.mission import Mission
from btnav.formats.mission import load_mission as _load_mission
from btnav.formats.scenario import Scenario
from btnav.formats.scenario import load_scenario as _load_scenario
from btnav.formats.trace import TraceWriter, check_trace_target, is_btnav_trace
from btnav.planning.route import Route, plan_route
from btnav.runner.checkpoint import Checkpointer, find_checkpoint
from btnav.runner.loop import Runner, TickView, trace_header
from btnav.runner.report import RunResult
from btnav.trees.mission import check_mission_tree

__all__ = ["RunResult", "TickView", "load_mission", "load_scenario", "plan", "run_mission"]


def load_mission(path: str | Path) -> Mission:
    """Read and check a mission file and its tree file (MissionError, one line with file:line:col, when
    either is wrong)."""
    mission = _load_mission(path)
    check_mission_tree(mission)
    return mission


def load_scenario(path: str | Path, mission: Mission) -> Scenario:
    """Read and check a scenario (a simulated world) for ``mission``."""
    return _load_scenario(path, mission)


def plan(mission: Mission, method: str | None = None, seed: int | None = None) -> Route:
    """The shortest closed tour of the mission's key points, with every leg's path."""
    return plan_route(mission, method=method, seed=seed)


def run_mission(
    mission: Mission | str | Path,
    *,
    driver: str = "sim",
    scenario: str | Path | None = None,
    seed: int | None = None,
    hz: float = 20.0,
    max_time_s: float | None = None,
    trace: str | Path | None = None,
    state: str | Path | None = None,
    resume: bool = False,
    restart: bool = False,
    force: bool = False,
    speed: float | None = None,
    on_tick: Callable[[TickView], None] | None = None,
    should_stop: Callable[[], str | None] | None = None,
) -> RunResult:
    """Run a mission to its end and return the report.

    ``driver`` names a driver set (``sim``, ``pi`` or a plugin); ``scenario`` and ``seed`` describe the
    simulated world, ``speed`` paces the simulator to the wall clock (1.0: real time). ``trace`` writes
    the flight record (an older trace is replaced only with ``force``); ``state`` is the checkpoint file
    (default: beside the trace, else in ``~/.local/state/btnav``). ``resume`` continues an interrupted run
    from its checkpoint (appending to its trace); ``restart`` starts again over one.
    """
    if not isinstance(mission, Mission):
        mission = load_mission(mission)
    simulated = driver == "sim"
    if not simulated and (scenario is not None or speed is not None or seed is not None):
        raise UsageError("--scenario, --seed, --realtime and --speed describe the simulator; a robot needs none")
    world = load_scenario(scenario, mission) if scenario is not None else None
    if resume and state is None and trace is None:
        found, trace_found = find_checkpoint(mission)
        state, trace = found, trace_found
    state_path = Path(state) if state is not None else _default_state(mission, trace)
    others = {"mission": mission.path, "scenario": scenario, "trace": trace}
    appending = resume and trace is not None and Path(trace).exists() and is_btnav_trace(trace)
    if trace is not None and not appending:  # refused before anything is created or locked
        check_trace_target(trace, force=force, not_one_of={"mission": mission.path, "scenario": scenario})
    checkpoints, resumed = Checkpointer.open(
        state_path,
        mission,
        resume=resume,
        restart=restart,
        others=others,
        trace=trace,
    )
    writer: TraceWriter | None = None
    drivers = None
    try:
        start_s = resumed.elapsed_s if resumed is not None else 0.0
        if trace is not None:
            header = trace_header(mission, str(scenario) if scenario else None, seed or 0, hz, driver, resumed)
            if appending and resumed is not None:
                writer, last_t = TraceWriter.append(trace, mission.digest, resumed.to_json(), durable=not simulated)
                start_s = max(start_s, last_t)
            else:
                writer = TraceWriter.create(trace, header, durable=not simulated)
        options: dict[str, object] = {}
        if simulated:
            options = {"scenario": world, "seed": seed or 0}
            if resumed is not None:
                options.update(start_cell=resumed.cell, start_facing=resumed.facing, start_s=start_s)
        drivers = build_drivers(driver, mission, **options)
        if simulated and speed is not None:
            from btnav.drivers.clock import PacedClock

            drivers.clock = PacedClock(drivers.clock, speed)
        runner = Runner(
            mission,
            drivers,
            hz=hz,
            max_time_s=max_time_s,
            trace=writer,
            on_tick=on_tick,
            watchdog=not simulated,
            checkpoints=checkpoints,
            resume=resumed,
            start_s=start_s,
            checkpoint_every_cell=not simulated,  # a simulated robot restarts at the checkpoint anyway
            should_stop=should_stop,
        )
        return runner.run()
    except BaseException:
        with contextlib.suppress(Exception):
            checkpoints.close()
        if writer is not None:
            with contextlib.suppress(Exception):
                writer.close()
        raise
    finally:
        if drivers is not None:
            drivers.close()


def _default_state(mission: Mission, trace: str | Path | None) -> Path:
    from btnav.formats.state import default_state_path

    return default_state_path(mission, trace)
