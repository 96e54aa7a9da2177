"""The JSON the page and other tools read: the mission (static, ``GET /api/mission``) and one snapshot per
moment (``GET /api/snapshot``, ``GET /api/stream``), checked against ``snapshot.schema.json``."""

from __future__ import annotations

import dataclasses
from typing import Any

from py_trees.common import Status

from btnav.angles import signed_diff_deg, theta_of, wrap_deg
from btnav.formats.mission import Mission
from btnav.planning.route import plan_route
from btnav.tools.view.capture import Capture, Pose, TreeShape
from btnav.tools.view.trail import Trail

FORMAT = "btnav-snapshot-1"
STATUS_NAMES = {
    Status.RUNNING: "running",
    Status.SUCCESS: "success",
    Status.FAILURE: "failure",
    Status.INVALID: "invalid",
}


def mission_json(mission: Mission, mode: str) -> dict[str, Any]:
    """What does not change during a run: the map, the key points, the planned tour, the tunables."""
    route = plan_route(mission)
    return {
        "format": FORMAT,
        "mode": mode,
        "name": mission.name,
        "rows": mission.grid.rows,
        "cols": mission.grid.cols,
        "grid": mission.grid.to_rows(),
        "cell_size_cm": mission.cell_size_cm,
        "keypoints": {name: list(cell) for name, cell in mission.keypoints.items()},
        "start": mission.start,
        "tour": list(route.order),
        "route": [list(c) for leg in route.legs for c in leg.path],
        "bearings": dataclasses.asdict(mission.bearings),
        "heading_tolerance_deg": mission.behaviour.heading_tolerance_deg,
        "obstacle_range_cm": mission.behaviour.obstacle_range_cm,
    }


def believed_pose(mission: Mission, cap: Capture) -> Pose:
    """The localiser's pose when there is one; else the cell plus the odometry offset, and the heading
    turned into a map angle around the direction faced."""
    if cap.pose is not None:
        return (float(cap.pose[0]), float(cap.pose[1]), float(cap.pose[2]))
    size = mission.cell_size_cm
    row = cap.cell[0] + cap.offset_cm[0] / size
    col = cap.cell[1] + cap.offset_cm[1] / size
    theta = theta_of(cap.facing)
    if cap.heading_deg is not None:
        theta += signed_diff_deg(cap.heading_deg, mission.bearings.of(cap.facing))
    return (round(row, 4), round(col, 4), round(wrap_deg(theta), 3))


def tree_json(shape: TreeShape, cap: Capture, number: int = 0) -> dict[str, Any]:
    """The tree below node ``number`` as nested ``{id, name, kind, status, feedback, children}``."""
    kids = shape.children_of(number, cap.order)
    return {
        "id": number,
        "name": shape.names[number],
        "kind": shape.kinds[number],
        "status": STATUS_NAMES[cap.statuses[number]],
        "feedback": cap.feedback[number],
        "children": [tree_json(shape, cap, k) for k in kids],
    }


def tip(shape: TreeShape, cap: Capture) -> dict[str, Any] | None:
    """The deepest running node, the one that decided this tick's command."""
    number, found = 0, None
    while cap.statuses[number] == Status.RUNNING:
        found = number
        kids = shape.children_of(number, cap.order)
        number = next((k for k in kids if cap.statuses[k] == Status.RUNNING), -1)
        if number < 0:
            break
    if found is None:
        return None
    return {"id": found, "name": shape.names[found], "feedback": cap.feedback[found]}


def snapshot(mission: Mission, shape: TreeShape, trail: Trail, cap: Capture, seq: int = 0) -> dict[str, Any]:
    """The snapshot of one capture (see ``snapshot.schema.json`` for every field)."""
    end = cap.end
    return {
        "format": FORMAT,
        "seq": seq,
        "tick": cap.tick,
        "time_s": round(cap.time_s, 6),
        "mission": mission.name,
        "cell": list(cap.cell),
        "facing": cap.facing,
        "pose": list(believed_pose(mission, cap)),
        "pose_sd_cm": cap.pose_sd_cm,
        "true_pose": None if cap.true_pose is None else [round(v, 4) for v in cap.true_pose],
        "visited": list(cap.visited),
        "remaining": list(cap.remaining),
        "next": cap.remaining[0] if cap.remaining else None,
        "leg": [list(c) for c in cap.leg],
        "path": [list(c) for c in trail.cells[: cap.path_len]],
        "true_path": [list(p) for p in trail.true[: cap.true_path_len]],
        "command": cap.command,
        "sensors": {
            "heading_deg": cap.heading_deg,
            "range_cm": cap.range_cm,
            "ticks": list(cap.ticks),
            "failing": list(cap.failing),
        },
        "compass": {"target_deg": cap.target_deg, "tolerance_deg": mission.behaviour.heading_tolerance_deg},
        "tip": tip(shape, cap),
        "tree": tree_json(shape, cap),
        "visits_id": shape.reordering,
        "events": [{"time_s": t, "kind": kind, "detail": detail} for t, kind, detail in cap.events],
        "blocked": [{"cell": list(c), "until_s": until} for c, until in cap.blocked],
        "obstacles": [list(c) for c in cap.obstacles],
        "fault": cap.fault,
        "status": None if end is None else end["status"],
        "reason": None if end is None else end["reason"],
        "report": end,
    }
