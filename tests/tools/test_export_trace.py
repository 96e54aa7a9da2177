"""btnav export-trace: every exported MCAP file read back with mcap's own reader, against its trace and schemas."""

from __future__ import annotations

import base64
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from btnav import __version__, api
from btnav.cli import main
from btnav.errors import TraceError, UsageError
from btnav.formats.mission import load_mission
from btnav.formats.trace import TraceReader
from btnav.tools.export_trace import CHANNELS, SCHEMAS, _Clock, export_trace, grid_message, pose_message
from btnav.tools.replay import Replayer
from tests.helpers import MISSIONS, trace_records

mcap_reader = pytest.importorskip("mcap.reader")
jsonschema = pytest.importorskip("jsonschema")

PAPER = MISSIONS / "paper.yaml"
DEAD_COMPASS = "faults:\n  - {sensor: compass, kind: error, from_s: 5, to_s: 100}\n"


def read_back(path: Path) -> tuple[dict[str, str], list[tuple[str, int, dict]], dict[str, dict[str, str]]]:
    """The channels (topic -> schema name), the messages in file order and the metadata, by mcap's reader;
    every message checked against the schema its channel names."""
    with open(path, "rb") as f:
        reader = mcap_reader.make_reader(f)
        summary = reader.get_summary()
        channels = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        messages = []
        validators: dict[int, jsonschema.Draft202012Validator] = {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            if schema.id not in validators:
                validators[schema.id] = jsonschema.Draft202012Validator(json.loads(schema.data))
            data = json.loads(message.data)
            validators[schema.id].validate(data)
            assert message.publish_time == message.log_time
            messages.append((channel.topic, message.log_time, data))
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return channels, messages, metadata


def check_against_trace(trace: Path, out: Path, simulated: bool = True) -> list[tuple[str, int, dict]]:
    """The checks every export passes: channels and schemas, counts per tick, monotonic times, metadata."""
    counts = export_trace(trace, out)
    channels, messages, metadata = read_back(out)
    assert channels == CHANNELS
    ticks = trace_records(trace, "tick")
    by_topic = {topic: [m for t, _, m in messages if t == topic] for topic in CHANNELS}
    assert {topic: len(found) for topic, found in by_topic.items()} == counts
    assert len(by_topic["/map"]) == 1
    assert len(by_topic["/robot/pose"]) == len(by_topic["/btnav/tick"]) == len(ticks)
    assert len(by_topic["/robot/true_pose"]) == (len(ticks) if simulated else 0)
    assert [m["i"] for m in by_topic["/btnav/tick"]] == [t["i"] for t in ticks]
    assert [m["command"]["text"] for m in by_topic["/btnav/tick"]] == [t["cmd"] for t in ticks]
    times = [ns for _, ns, _ in messages]
    assert times == sorted(times), "log times go back"
    for _, ns, data in messages:
        assert data["timestamp"] == {"sec": ns // 10**9, "nsec": ns % 10**9}
    branches = [m["branch"] for m in by_topic["/btnav/tree"]]
    assert branches and all(a != b for a, b in zip(branches, branches[1:]))
    assert all(b[0] == branches[0][0] for b in branches)  # every branch starts at the root
    header = TraceReader(trace).header
    assert metadata["btnav"]["mission"] == header["mission_name"]
    assert metadata["btnav"]["digest"] == header["digest"]
    assert metadata["btnav"]["btnav_version"] == __version__
    ends = [m for m in by_topic["/btnav/events"] if m["message"].startswith("end: ")]
    assert len(ends) == len(trace_records(trace, "end"))
    events = [m for m in by_topic["/btnav/events"] if not m["message"].startswith(("end: ", "sensor", "resumed"))]
    assert [m["message"] for m in events] == [f"{e['kind']}: {e['detail']}" for e in trace_records(trace, "event")]
    return messages


def test_a_clean_run(tmp_path):
    """A simulated run of the paper's mission: every channel, one pose and one tick message per tick."""
    trace = tmp_path / "t.jsonl"
    api.run_mission(PAPER, trace=trace, state=tmp_path / "s.json")
    messages = check_against_trace(trace, tmp_path / "run.mcap")
    ticks = trace_records(trace, "tick")
    first_tick = next(m for topic, _, m in messages if topic == "/btnav/tick")
    assert first_tick["t"] == ticks[0]["t"] and first_tick["sensors"]["heading_deg"] == ticks[0]["heading"]
    last_log = [m for topic, _, m in messages if topic == "/btnav/events"][-1]
    assert last_log["level"] == 2 and "success" in last_log["message"]  # INFO


def test_a_faulty_run(tmp_path):
    """A run whose compass dies: the sensor fault and the failing end are logged, WARNING then ERROR."""
    scenario = tmp_path / "dead.yaml"
    scenario.write_text(DEAD_COMPASS)
    trace = tmp_path / "t.jsonl"
    result = api.run_mission(PAPER, scenario=scenario, trace=trace, state=tmp_path / "s.json")
    assert result.status == "failure"
    messages = check_against_trace(trace, tmp_path / "run.mcap")
    logs = [(m["level"], m["message"]) for topic, _, m in messages if topic == "/btnav/events"]
    assert (3, "sensor fault: compass failing") in logs
    assert logs[-1][0] == 4 and "compass unreadable" in logs[-1][1]
    ticks = [m for topic, _, m in messages if topic == "/btnav/tick"]
    assert any(m["sensors"]["heading_deg"] is None and m["sensors"]["failing"] == ["compass"] for m in ticks)


def test_a_resumed_run(tmp_path):
    """A run stopped by --max-time and resumed into the same trace: both parts, their ends and the resume."""
    trace = tmp_path / "t.jsonl"
    state = tmp_path / "t.jsonl.state.json"
    api.run_mission(PAPER, trace=trace, state=state, max_time_s=20.0)
    api.run_mission(PAPER, trace=trace, state=state, resume=True)
    assert len(trace_records(trace, "resume")) == 1 and len(trace_records(trace, "end")) == 2
    messages = check_against_trace(trace, tmp_path / "run.mcap")
    logs = [m["message"] for topic, _, m in messages if topic == "/btnav/events"]
    assert logs[-1].startswith("end: success") and any(m.startswith("resumed at") for m in logs)
    assert sum(m.startswith("end: failure: out of time") for m in logs) == 1


def test_a_resumed_run_into_a_new_trace(tmp_path):
    """A resumed run's own trace (the checkpoint in its header) exports from its first tick on."""
    state = tmp_path / "s.json"
    api.run_mission(PAPER, state=state, max_time_s=25.0)
    second = tmp_path / "second.jsonl"
    api.run_mission(PAPER, state=state, trace=second, resume=True)
    check_against_trace(second, tmp_path / "run.mcap")


def test_log_times_never_go_back():
    """A resumed part that restarts before the last tick (an older checkpoint) is shifted to follow it."""
    clock = _Clock()
    assert clock.at(10.0) == 10 * 10**9 and clock.at(20.0) == 20 * 10**9
    assert clock.at(15.0, restart=True) == 20 * 10**9
    assert clock.at(15.05) == 20 * 10**9 + 50_000_000
    assert clock.at(16.0, restart=True) == 21 * 10**9  # no jump back: no shift


def test_map_and_poses_in_the_map_frame(tmp_path):
    """The grid is stored bottom row first with a blocked byte; a pose's yaw is 90 deg less its clockwise heading."""
    mission = load_mission(PAPER)
    grid = grid_message(mission, 0)
    cells = np.frombuffer(base64.b64decode(grid["data"]), dtype=np.uint8).reshape(mission.grid.rows, -1, 5)
    np.testing.assert_array_equal(cells[..., 4][::-1].astype(bool), mission.grid.blocked)
    assert grid["column_count"] == mission.grid.cols and grid["cell_size"]["x"] == pytest.approx(0.6096)
    rows = mission.grid.rows
    facing_right = pose_message(mission, [rows - 1, 0, 90.0], 0)["pose"]
    assert facing_right["position"] == {"x": pytest.approx(0.3048), "y": pytest.approx(0.3048), "z": 0.0}
    assert facing_right["orientation"]["z"] == pytest.approx(0.0, abs=1e-12) and facing_right["orientation"]["w"] == 1
    forward = pose_message(mission, [0, 0, 0.0], 0)["pose"]["orientation"]
    assert forward["z"] == pytest.approx(math.sin(math.pi / 4)) and forward["w"] == pytest.approx(math.cos(math.pi / 4))


def test_the_tree_is_the_replayed_tree(tmp_path):
    """Each /btnav/tree message is the replayed tree at its tick: the same branch, the root's status."""
    trace = tmp_path / "t.jsonl"
    api.run_mission(PAPER, trace=trace, state=tmp_path / "s.json")
    export_trace(trace, tmp_path / "run.mcap")
    _, messages, _ = read_back(tmp_path / "run.mcap")
    trees = {m["i"]: m for topic, _, m in messages if topic == "/btnav/tree"}
    for tick in Replayer(trace).ticks():
        if tick.record["i"] in trees:
            shown = trees[tick.record["i"]]
            assert shown["tree"]["status"] == tick.root.status.value
            assert shown["branch"][-1] == tick.root.tip().name


def test_a_damaged_trace_is_refused_as_replay_refuses_it(tmp_path, capsys):
    """A damaged line is the same one-line error as replay's, exit 2, and no MCAP file is left."""
    trace = tmp_path / "t.jsonl"
    api.run_mission(PAPER, trace=trace, state=tmp_path / "s.json")
    lines = trace.read_text().splitlines()
    lines[100] = lines[100].replace('"cell":[', '"cell":"x",[', 1)
    trace.write_text("\n".join(lines) + "\n")
    with pytest.raises(TraceError) as replayed:
        list(Replayer(trace).ticks())
    out = tmp_path / "run.mcap"
    assert main(["export-trace", str(trace), "-o", str(out)]) == 2
    assert capsys.readouterr().err == f"{replayed.value}\n"
    assert not out.exists() and list(tmp_path.glob("*.mcap*")) == []


def test_without_the_mcap_library(tmp_path, monkeypatch):
    """When mcap is not installed the command says how to get it, in one line."""
    trace = tmp_path / "t.jsonl"
    api.run_mission(PAPER, trace=trace, state=tmp_path / "s.json")
    monkeypatch.setitem(sys.modules, "mcap.writer", None)
    with pytest.raises(UsageError, match=r"pip install 'btnav\[mcap\]'"):
        export_trace(trace, tmp_path / "run.mcap")


def test_the_command(tmp_path, capsys):
    """`btnav export-trace TRACE -o RUN.mcap` prints the messages per channel."""
    trace = tmp_path / "t.jsonl"
    api.run_mission(PAPER, trace=trace, state=tmp_path / "s.json")
    assert main(["export-trace", str(trace), "-o", str(tmp_path / "run.mcap")]) == 0
    assert f"{len(trace_records(trace, 'tick'))} ticks" in capsys.readouterr().out


def test_schemas_are_valid_json_schemas():
    """Every schema is a valid JSON Schema, and the Foxglove ones carry Foxglove's names and fields."""
    for name, schema in SCHEMAS.items():
        jsonschema.Draft202012Validator.check_schema(schema)
        assert schema["title"] == name
    assert {"frame_id", "pose", "column_count", "cell_size", "row_stride", "cell_stride", "fields", "data"} <= set(
        SCHEMAS["foxglove.Grid"]["properties"]
    )
    assert set(SCHEMAS["foxglove.Log"]["properties"]) == {"timestamp", "level", "message", "name", "file", "line"}
