"""The hand-over between the tick loop and the viewers of a live run.

The loop calls :meth:`Hub.on_tick` after every tick. It adds to the trail and, only when some viewer is
waiting and the last capture is at least :data:`MIN_INTERVAL_S` of wall time old, makes a capture (tens
of microseconds) and wakes the viewers. It never waits for a viewer: the HTTP threads turn captures into
JSON, once per capture however many viewers there are, and a slow viewer simply gets the newest one when
it is ready again. So snapshots are made only as often as viewers can use them, and never faster than
:data:`MIN_INTERVAL_S`.
"""

from __future__ import annotations

import dataclasses
import json
import threading
import time
from typing import Any

import py_trees

from btnav import blackboard as bb
from btnav.formats.mission import Mission
from btnav.runner.loop import TickView
from btnav.tools.view.capture import Capture, TreeShape, capture
from btnav.tools.view.snapshot import mission_json, snapshot
from btnav.tools.view.trail import Trail

_STORE = py_trees.blackboard.Blackboard.storage
#: At most this often (wall time) a capture is made: 20 a second, the robot's own tick rate.
MIN_INTERVAL_S = 0.05


def encode(doc: Any) -> bytes:
    """Compact JSON, as every endpoint sends it."""
    return json.dumps(doc, separators=(",", ":"), allow_nan=False).encode()


class Hub:
    """One live run's view: fed by the loop's thread, read by any number of HTTP threads."""

    mode = "live"

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        self.mission_bytes = encode(mission_json(mission, self.mode))
        self.shape: TreeShape | None = None  # known from the first tick on
        self.trail = Trail()
        self.stop_requested = False
        self.wanted = True
        self.ended = False
        self.captures = 0
        self._cond = threading.Condition()
        self._seq = 0
        self._latest: Capture | None = None
        self._last: TickView | None = None
        self._last_wall = -1.0
        self._json_lock = threading.Lock()
        self._json: tuple[int, bytes] = (-1, b"")

    # --- the loop's side ---------------------------------------------------------------------------

    def on_tick(self, view: TickView) -> None:
        """After each tick: extend the trail; capture only if a viewer waits and the last one is old."""
        self._last = view
        self.trail.add(_STORE[bb.CELL.path], view.true_pose)  # type: ignore[arg-type]
        if not self.wanted:
            return
        now = time.monotonic()
        if now - self._last_wall < MIN_INTERVAL_S:
            return
        self._last_wall = now
        self._publish(self._capture(view))

    def finish(self, report: dict[str, Any] | None) -> None:
        """After the run: the final capture, with the status, the reason and the report (None: the run
        broke off with an error, which the command prints)."""
        last = self._last
        cap = dataclasses.replace(self._capture(last), end=report) if last is not None and report else None
        self._publish(cap, ended=True)

    def _capture(self, view: TickView) -> Capture:
        if self.shape is None or self.shape.nodes[0] is not view.root:
            self.shape = TreeShape.of(view.root)
        trail, world = self.trail, view.world
        obstacles = sorted(world.obstacle_cells()) if world is not None else ()
        truth = view.true_pose
        pose = None if truth is None else (truth[0], truth[1], truth[2])
        return capture(self.shape, view.tick, view.now_s, pose, len(trail.cells), len(trail.true), obstacles)

    def _publish(self, cap: Capture | None, ended: bool = False) -> None:
        with self._cond:
            self.wanted = False
            if cap is not None:
                self.captures += 1
                self._latest = cap
                self._seq += 1
            self.ended = self.ended or ended
            self._cond.notify_all()

    # --- the viewers' side -------------------------------------------------------------------------

    def wait_newer(self, seq: int, timeout_s: float) -> tuple[int, Capture | None]:
        """The newest capture once it is newer than ``seq`` (or after ``timeout_s``, or at the end);
        None before the first tick."""
        with self._cond:
            if self._seq <= seq and not self.ended:
                self.wanted = True
                self._cond.wait_for(lambda: self._seq > seq or self.ended, timeout_s)
            return self._seq, self._latest

    def snapshot_bytes(self, seq: int, cap: Capture) -> bytes:
        """The JSON of one capture, made once however many viewers ask."""
        assert self.shape is not None
        with self._json_lock:
            if self._json[0] != seq:
                self._json = (seq, encode(snapshot(self.mission, self.shape, self.trail, cap, seq)))
            return self._json[1]

    def request_stop(self) -> bool:
        """Ask the run to stop (the runner does at its next tick); False when it has already ended."""
        if self.ended:
            return False
        self.stop_requested = True
        return True
