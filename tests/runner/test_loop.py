"""End to end on the simulator: the same tree and runner a Pi uses, in a simulated world."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from btnav.drivers.sim import build_sim_drivers
from btnav.formats.mission import load_mission
from btnav.formats.scenario import load_scenario
from btnav.formats.trace import TraceWriter
from btnav.planning.route import plan_route
from btnav.runner.loop import Runner, trace_header
from tests.helpers import MISSIONS, btnav, trace_records

CORRIDOR = """\
name: detour
map:
  grid: |
    ........
    .######.
    ........
keypoints:
  home: [0, 0]
  goal: [0, 7]
start: home
start_facing: right
bearings: {forward: 0, right: 90, backward: 180, left: 270}
"""


def run(mission_path: Path, scenario_text: str | None = None, seed: int = 0, trace: Path | None = None):
    mission = load_mission(mission_path)
    scenario = None
    if scenario_text is not None:
        path = mission_path.parent / "scenario.yaml"
        path.write_text(scenario_text)
        scenario = load_scenario(path, mission)
    drivers = build_sim_drivers(mission, scenario, seed=seed)
    writer = TraceWriter.create(trace, trace_header(mission, None, seed, 20.0, "sim")) if trace else None
    try:
        return mission, Runner(mission, drivers, trace=writer).run()
    finally:
        drivers.close()


def test_clear_world_follows_the_plan(write_mission):
    """A clear world: visits in the planned order, cells travelled equal the planned length, no collision."""
    path = write_mission(CORRIDOR)
    mission, result = run(path, "robot: {compass_noise_deg: 0, range_noise_cm: 0}\n")
    route = plan_route(mission)
    assert result.status == "success"
    assert result.visited == list(route.order[1:])
    assert result.cells_travelled == route.length
    assert result.collisions == 0 and result.replans == 0


def test_person_who_crosses_and_leaves(write_mission):
    """A person crossing the corridor: the robot waits, does not replan, and succeeds."""
    path = write_mission(CORRIDOR)
    _, result = run(path, "obstacles:\n  - {cell: [0, 3], from_s: 0, to_s: 4}\n")
    assert result.status == "success"
    assert result.obstacle_waits >= 1 and result.replans == 0


def test_person_who_stays_makes_a_detour(write_mission):
    """Someone standing on the short way: wait, try, replan, take the detour, succeed."""
    path = write_mission(CORRIDOR)
    _, result = run(path, "obstacles:\n  - {cell: [0, 3], from_s: 0}\n")
    assert result.status == "success", result.reason
    assert result.replans >= 1 and result.collisions == 0
    assert result.visited == ["goal", "home"]


def test_enclosed_keypoint_fails_naming_it(write_mission):
    """A key point that the real world walls in: the mission fails with a reason naming the cell."""
    path = write_mission(
        CORRIDOR.replace("start_facing: right\n", "start_facing: right\nbehaviour: {mission_timeout_s: 120}\n")
    )
    scenario = "world:\n  grid: |\n    .....#..\n    .######.\n    .....#..\n"
    _, result = run(path, scenario)
    assert result.status == "failure"
    assert "goal" in result.reason
    assert result.collisions == 0


def test_noise_and_dropouts(write_mission):
    """Noisy compass and ultrasonic with dropouts: the mission still succeeds."""
    path = write_mission(CORRIDOR)
    _, result = run(path, "robot: {compass_noise_deg: 1.0, range_noise_cm: 3.0, range_dropout: 0.2}\n")
    assert result.status == "success" and result.collisions == 0


def test_same_seed_same_trace(write_mission, tmp_path):
    """The same mission, scenario and seed give byte-identical traces."""
    path = write_mission(CORRIDOR)
    scenario = (
        "robot: {compass_noise_deg: 1.0}\nobstacles:\n  - {walk: [[0, 2], [0, 3], [0, 4]], from_s: 1, step_s: 2}\n"
    )
    for name in ("a.jsonl", "b.jsonl"):
        run(path, scenario, seed=4, trace=tmp_path / name)
    assert (tmp_path / "a.jsonl").read_bytes() == (tmp_path / "b.jsonl").read_bytes()


def test_dead_compass_fails_with_motors_stopped(write_mission, tmp_path):
    """A compass dead longer than compass_timeout_s fails the mission with that reason; the last command is stop."""
    path = write_mission(CORRIDOR)
    _, result = run(path, "faults:\n  - {sensor: compass, kind: error, from_s: 1}\n", trace=tmp_path / "t.jsonl")
    assert result.status == "failure" and "compass unreadable" in result.reason
    records = trace_records(tmp_path / "t.jsonl")
    assert records[-1]["type"] == "end" and records[-1]["cmd"] == "stop"
    assert [r for r in records if r["type"] == "tick"][-1]["cmd"] == "stop"


def test_run_json_and_exit_codes(tmp_path):
    """`btnav run --json` reports the fields; exit 0 on success."""
    out = btnav("run", "missions/paper.yaml", "--json", "--trace", str(tmp_path / "t.jsonl"))
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["status"] == "success" and data["visited"][-1] == "home"
    for key in (
        "reason",
        "ticks",
        "time_s",
        "cells_travelled",
        "replans",
        "obstacle_waits",
        "collisions",
        "final_cell",
    ):
        assert key in data


def test_replay_rebuilds_the_recorded_moment(tmp_path):
    """`btnav replay` rebuilds the tree at a tick and its command matches the recorded one."""
    trace = tmp_path / "t.jsonl"
    assert btnav("run", "missions/paper.yaml", "--trace", str(trace)).returncode == 0
    out = btnav("replay", str(trace), "--tick", "200")
    assert out.returncode == 0, out.stderr
    assert "(matches)" in out.stdout and "tick 200" in out.stdout


#: Scenarios whose sensors fail on purpose: the mission ends in a fault naming the sensor, never a collision.
FAULTED = {"faults.yaml": "ultrasonic silent"}  # its ultrasonic is silent for 5 s


@pytest.mark.parametrize(
    "scenario",
    sorted((MISSIONS / "scenarios").glob("*.yaml")),
    ids=lambda p: p.name,
)
def test_mall_scenarios_succeed(scenario):
    """The shipped mall scenarios all end home without a collision, truly (the simulator judges), but those
    whose sensors fail on purpose, which end in a fault naming the sensor."""
    out = btnav("run", "missions/mall.yaml", "--scenario", str(scenario), "--json")
    data = json.loads(out.stdout)
    if scenario.name in FAULTED:
        assert out.returncode == 1 and FAULTED[scenario.name] in data["reason"]
    else:
        assert out.returncode == 0, data["reason"]
    assert data["collisions"] == 0


def test_bad_scenario_is_one_line(tmp_path):
    """A malformed scenario exits 2 with file:line."""
    bad = tmp_path / "s.yaml"
    bad.write_text("obstacles:\n  - {cell: [99, 0]}\n")
    out = btnav("run", "missions/paper.yaml", "--scenario", str(bad))
    assert out.returncode == 2 and out.stderr.startswith(f"{bad}:2:")


def test_trace_write_error_mid_run_stops_the_robot(write_mission, tmp_path):
    """A trace write that fails mid-run (disk full) stops the robot and says so in the reason."""
    import errno

    mission = load_mission(write_mission(CORRIDOR))
    drivers = build_sim_drivers(mission)
    writer = TraceWriter.create(tmp_path / "t.jsonl", trace_header(mission, None, 0, 20.0, "sim"))

    class FullDisk:
        closed = False

        def write(self, text: str) -> int:
            raise OSError(errno.ENOSPC, "No space left on device")

        def flush(self) -> None: ...

        def close(self) -> None: ...

    writer._file = FullDisk()  # type: ignore[assignment]
    result = Runner(mission, drivers, trace=writer).run()
    assert result.status == "failure" and "No space left" in result.reason
    assert drivers.world.motion.action == "stop"


PERSON_WHO_STAYS = "robot: {range_dropout: 0.2}\nobstacles:\n  - {cell: [0, 3], from_s: 0}\n"


def test_missed_echoes_do_not_let_the_robot_creep_into_a_person(write_mission):
    """With one ping in five lost, a person who stays is still waited for, looked around and avoided."""
    path = write_mission(CORRIDOR)
    for seed in range(3):
        _, result = run(path, PERSON_WHO_STAYS, seed=seed)
        assert result.status == "success", result.reason
        assert result.collisions == 0 and result.replans >= 1 and result.obstacle_waits >= 1


def test_a_person_who_stays_is_waited_for_once(write_mission):
    """... and waited for once: the detour it replans is clear."""
    path = write_mission(CORRIDOR)
    for seed in range(3):
        _, result = run(path, PERSON_WHO_STAYS, seed=seed)
        assert result.obstacle_waits == 1


def test_replanning_from_a_cell_once_seen_blocked(write_mission):
    """A cell seen blocked, then driven into when it cleared, is no obstacle to replanning from it."""
    one_row = CORRIDOR.replace("    ........\n    .######.\n    ........\n", "    .......\n")
    assert one_row != CORRIDOR
    path = write_mission(one_row.replace("goal: [0, 7]", "goal: [0, 6]"))
    scenario = (
        "robot: {compass_noise_deg: 0, range_noise_cm: 0}\nobstacles:\n"
        "  - {cell: [0, 3], from_s: 0, to_s: 15}\n  - {cell: [0, 4], from_s: 0, to_s: 100}\n"
    )
    _, result = run(path, scenario)
    assert result.status == "success", result.reason


def test_failing_ultrasonic_stops_the_robot_then_it_goes_on(write_mission):
    """While the ultrasonic's driver fails the robot stands still; a short fault, then it goes on."""
    path = write_mission(CORRIDOR)
    scenario = (
        "faults:\n  - {sensor: range, kind: error, from_s: 1, to_s: 2.5}\nobstacles:\n  - {cell: [0, 3], from_s: 0}\n"
    )
    _, result = run(path, scenario)
    assert result.status == "success" and result.collisions == 0 and result.sensor_faults > 0


def test_dead_ultrasonic_fails_the_mission_with_a_reason(write_mission):
    """An ultrasonic whose driver keeps failing ends the mission with that reason, motors stopped."""
    path = write_mission(CORRIDOR)
    _, result = run(path, "faults:\n  - {sensor: range, kind: error, from_s: 1}\n")
    assert result.status == "failure" and "ultrasonic silent" in result.reason and result.collisions == 0


def test_replans_off_the_tick_keep_the_trace_deterministic_and_replay(tmp_path):
    """A replan's answer is taken when its modelled time has passed (simulated: the same bytes every time) or
    when the worker is done (a wall clock, as on a robot); either way the trace says when, and replay follows."""
    from btnav.tools.replay import check

    mall = load_mission(MISSIONS / "mall.yaml")
    crowd = load_scenario(MISSIONS / "scenarios" / "mall-crowd.yaml", mall)
    traces = []
    for name, wall in (("a.jsonl", False), ("b.jsonl", False), ("wall.jsonl", True)):
        drivers = build_sim_drivers(mall, crowd, seed=3)
        writer = TraceWriter.create(tmp_path / name, trace_header(mall, None, 3, 20.0, "sim"))
        result = Runner(mall, drivers, trace=writer, wall_clock_answers=wall).run()
        answered = [r for r in trace_records(tmp_path / name, "tick") if r.get("answered")]
        assert result.status == "success" and result.replans >= 1 and len(answered) >= result.replans
        assert any(r["msg"].startswith("replanning: ") for r in trace_records(tmp_path / name, "tick"))
        ok, summary = check(tmp_path / name)
        assert ok, summary
        traces.append((tmp_path / name).read_bytes())
    assert traces[0] == traces[1]
