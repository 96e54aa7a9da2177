"""Snapshots and the mission document: valid against the schema at every moment of a run, with plain
names, the believed pose from the cell and the odometry, and the tip that chose the command."""

from __future__ import annotations

import json

import jsonschema
import pytest

from btnav import blackboard as bb
from btnav.drivers.sim import build_sim_drivers
from btnav.formats.mission import load_mission
from btnav.formats.scenario import load_scenario
from btnav.runner.loop import Runner, TickView
from btnav.tools.view.capture import TreeShape, capture
from btnav.tools.view.hub import Hub
from btnav.tools.view.snapshot import believed_pose, mission_json
from btnav.trees.mission import create_mission_tree
from tests.helpers import MISSIONS
from tests.tools.viewing import SCHEMA


def snapshots_of_a_run(mission_name: str, scenario: str | None = None, every: int = 20) -> list[dict]:
    """Snapshots of a simulated run every ``every`` ticks and at the end, as the server sends them."""
    mission = load_mission(MISSIONS / mission_name)
    world = load_scenario(MISSIONS / "scenarios" / scenario, mission) if scenario else None
    runner = Runner(mission, build_sim_drivers(mission, scenario=world, seed=0), max_time_s=90)
    hub, out = Hub(mission), []

    def on_tick(view: TickView) -> None:
        hub.wanted = view.tick % every == 0
        hub._last_wall = -1.0  # no rate limit here: one capture every ``every`` ticks
        hub.on_tick(view)
        if hub.wanted is False and view.tick % every == 0:
            seq, cap = hub.wait_newer(-1, 0)
            out.append(json.loads(hub.snapshot_bytes(seq, cap)))

    runner.on_tick = on_tick
    result = runner.run()
    hub.finish(result.as_json())
    seq, cap = hub.wait_newer(-1, 0)
    out.append(json.loads(hub.snapshot_bytes(seq, cap)))
    return out


@pytest.fixture(scope="module")
def crowd_snapshots() -> list[dict]:
    return snapshots_of_a_run("mall.yaml", "mall-crowd.yaml")


def test_every_snapshot_of_a_run_is_valid(crowd_snapshots):
    """Snapshots of a run with waits and replans all pass the published JSON Schema."""
    validator = jsonschema.Draft202012Validator(SCHEMA)
    for snap in crowd_snapshots:
        errors = sorted(validator.iter_errors(snap), key=lambda e: e.path)
        assert not errors, f"tick {snap['tick']}: {errors[0].message} at {list(errors[0].path)}"


def test_the_schema_itself_is_valid():
    """snapshot.schema.json is a valid draft 2020-12 schema."""
    jsonschema.Draft202012Validator.check_schema(SCHEMA)


def test_snapshots_follow_the_robot(crowd_snapshots):
    """Between snapshots the tick, the cell and the tip change; the path driven only grows."""
    assert len({s["tick"] for s in crowd_snapshots}) == len(crowd_snapshots)
    assert len({tuple(s["cell"]) for s in crowd_snapshots}) > 5
    assert len({s["tip"]["name"] for s in crowd_snapshots if s["tip"]}) >= 2
    lengths = [len(s["path"]) for s in crowd_snapshots]
    assert lengths == sorted(lengths) and lengths[-1] > 10


def test_status_only_at_the_end(crowd_snapshots):
    """status, reason and report are null while the run goes on, and set in the last snapshot."""
    assert all(s["status"] is None and s["report"] is None for s in crowd_snapshots[:-1])
    last = crowd_snapshots[-1]
    assert last["status"] in ("success", "failure") and last["reason"] and last["report"]["ticks"] == last["tick"]


def test_tree_names_are_plain(crowd_snapshots):
    """Node names are the behaviours' own: repeated ones are not decorated with asterisks."""
    names = []

    def walk(node: dict) -> None:
        names.append(node["name"])
        for child in node["children"]:
            walk(child)

    walk(crowd_snapshots[0]["tree"])
    assert names.count("Step") == 8 and not any("*" in n for n in names)


def test_tip_is_the_deepest_running_node(crowd_snapshots):
    """The tip is running, and no running node lies below it."""
    snap = next(s for s in crowd_snapshots if s["tip"])

    def find(node: dict, wanted: int) -> dict | None:
        if node["id"] == wanted:
            return node
        return next((f for c in node["children"] if (f := find(c, wanted))), None)

    tip = find(snap["tree"], snap["tip"]["id"])
    assert tip is not None and tip["status"] == "running"
    assert all(c["status"] != "running" for c in tip["children"])


def test_compass_target_while_aligning(crowd_snapshots):
    """While a step runs the dial has a target bearing and the mission's tolerance."""
    steps = [s for s in crowd_snapshots if s["tip"] and s["tip"]["name"] in ("Align heading", "Drive")]
    assert steps and all(s["compass"]["target_deg"] is not None for s in steps)
    assert all(s["compass"]["tolerance_deg"] == 2.0 for s in steps)


def test_believed_pose_is_the_localisers():
    """The view shows the localiser's pose (/robot/pose: row and column in cells, map angle), whatever the cell."""
    mission = load_mission(MISSIONS / "paper.yaml")
    bb.reset(mission)
    bb.put(bb.POSE, (9.0, 0.5, 92.5))
    bb.put(bb.CELL, (9, 0))
    cap = capture(TreeShape.of(create_mission_tree(mission)), 1, 0.05, None)
    assert believed_pose(mission, cap) == pytest.approx((9.0, 0.5, 92.5))


def test_mission_document():
    """The mission document has the grid, the key points, the planned tour and the tunables."""
    mission = load_mission(MISSIONS / "paper.yaml")
    doc = mission_json(mission, "live")
    assert doc["rows"] == 10 and doc["cols"] == 8 and len(doc["grid"]) == 10 and doc["grid"][1] == "..##...."
    assert doc["keypoints"]["a"] == [0, 7] and doc["mode"] == "live"
    assert doc["tour"][0] == doc["tour"][-1] == "home" and doc["route"][0] == doc["route"][-1] == [9, 0]
    assert doc["obstacle_range_cm"] == 100.0 and doc["heading_tolerance_deg"] == 2.0
