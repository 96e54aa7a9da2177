"""When the way ahead is blocked: wait for it to clear, replan around it, or wait and retry."""

from __future__ import annotations

import functools
from typing import Any

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours.background import Job
from btnav.behaviours.base import MissionBehaviour
from btnav.behaviours.geometry import active_blocked, distance_to_go_cm, mark_blocked, next_step
from btnav.behaviours.ports import tunable
from btnav.errors import PlanningError
from btnav.planning.grid import Cell
from btnav.planning.route import Route, replan

__all__ = ["ObstacleWait", "Replan", "RetryUntilTimeout", "modelled_replan_s"]


#: The way must read clear this long before the wait ends: a person's echo is lost now and then (clothes
#: absorb pings), and one reading of the wall behind them is no way through.
CLEAR_S = 0.3


class ObstacleWait(MissionBehaviour):
    """Stopped, RUNNING while the way ahead is blocked; SUCCESS when it has read clear for CLEAR_S; FAILURE
    after the wait.

    Every wait is counted once in ``/mission/events``: a wait whose obstacle was first seen while
    aligning counts as well, and a wait that a missed echo interrupted and that goes on is the same one.
    """

    READS = (
        bb.RANGE_CM,
        bb.RANGE_EXPLAINED,
        bb.HEADING_DEG,
        bb.LEG,
        bb.CELL,
        bb.OFFSET_CM,
        bb.NOW_S,
        bb.EVENTS,
        bb.OBSTACLE_SEEN,
    )
    WRITES = (bb.MOTION, bb.EVENTS, bb.OBSTACLE_SEEN)
    PORTS = (tunable("wait_s", "obstacle_wait_s"),)
    NAME = "Wait for obstacle"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.since_s = 0.0
        self.clear_since: float | None = None  # when the way ahead last started to read clear
        self.counted: tuple[Cell, str, float] | None = None  # the wait last counted: (cell, direction, first seen)

    def initialise(self) -> None:
        """Start the wait, or go on with one a missed echo interrupted a moment ago."""
        now = self.get(bb.NOW_S)
        ahead = next_step(self.get(bb.LEG), self.get(bb.CELL))
        seen = self.recent_obstacle(ahead[1], now) if ahead is not None else None
        self.since_s = seen[2] if seen is not None else now
        self.clear_since = None
        wait = (self.get(bb.CELL), ahead[1] if ahead is not None else "", self.since_s)
        if wait != self.counted:
            self.counted = wait
            self.put(bb.EVENTS, [*self.get(bb.EVENTS), (now, "wait", str(self.get(bb.CELL)))])

    def update(self) -> Status:
        self.command("stop")
        step_ahead = next_step(self.get(bb.LEG), self.get(bb.CELL))
        if step_ahead is None:
            self.feedback_message = "no step ahead to wait for"
            return Status.FAILURE
        waited = self.get(bb.NOW_S) - self.since_s
        to_go = distance_to_go_cm(self.mission, self.get(bb.OFFSET_CM), step_ahead[1])
        now = self.get(bb.NOW_S)
        if not self.way_blocked(self.get(bb.RANGE_CM), to_go):
            self.clear_since = now if self.clear_since is None else self.clear_since
            if now - self.clear_since >= CLEAR_S:
                self.feedback_message = f"way to {step_ahead[0]} clear after {waited:.1f} s"
                return Status.SUCCESS
            self.feedback_message = f"way to {step_ahead[0]} reads clear: making sure"
            return Status.RUNNING
        self.clear_since = None
        self.note_obstacle(step_ahead[1], self.get(bb.NOW_S))
        limit = self.port("wait_s")
        if waited >= limit:
            self.feedback_message = f"{step_ahead[0]} still blocked after {waited:.1f} s"
            return Status.FAILURE
        self.feedback_message = f"blocked at {step_ahead[0]}: waiting {waited:.1f} / {limit:g} s"
        return Status.RUNNING


#: What a replan costs in simulated mission time, per pair of key points (the tour solver) and per cell of
#: each key point's distance field: this machine's measured cost (``python -m bench.ticks`` prints both).
REPLAN_S_PER_PAIR = 4e-5
REPLAN_S_PER_FIELD_CELL = 2e-8


def modelled_replan_s(points: int, free_cells: int) -> float:
    """The mission time a simulated replan of ``points`` key points on ``free_cells`` takes."""
    return REPLAN_S_PER_PAIR * points**2 + REPLAN_S_PER_FIELD_CELL * (points + 1) * free_cells


class Replan(MissionBehaviour):
    """Avoid the blocked cell ahead for ``blocked_ttl_s`` and re-solve the unvisited key points from here.

    Rewrites ``/mission/remaining`` (new order, home last) and ``/mission/leg``, with the mission's own
    tour solver. Key points the blockages cut off are put off until the others are visited (blockages
    expire); FAILURE, naming them, only when none of the remaining key points can be reached now (the
    tree then waits and retries).

    The solver runs off the tick (it takes seconds on a Pi B+ for 100 key points): submitted in
    ``initialise``, RUNNING and stopped ("replanning: 120 ms") until the frame says its answer is ready.
    """

    READS = (bb.CELL, bb.LEG, bb.NOW_S, bb.BLOCKED, bb.REMAINING, bb.EVENTS, bb.ANSWERED, bb.PLANNER_JOB)
    WRITES = (bb.BLOCKED, bb.REMAINING, bb.LEG, bb.EVENTS, bb.PLANNER_JOB, bb.MOTION)
    PORTS = (tunable("blocked_ttl_s", "blocked_ttl_s"),)
    NAME = "Replan"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.job: Job[Route] | None = None
        self.cut: Cell = (0, 0)  # the cell whose blockage asked for the replan

    def initialise(self) -> None:
        """Mark the cell ahead blocked and hand the tour solver, with copies of what it needs, to a worker."""
        here, now = self.get(bb.CELL), self.get(bb.NOW_S)
        blocked = self.get(bb.BLOCKED)
        ahead = next_step(self.get(bb.LEG), here)
        if ahead is not None:
            blocked = mark_blocked(blocked, [ahead[0]], now + self.port("blocked_ttl_s"))
            self.put(bb.BLOCKED, blocked)
        self.cut = ahead[0] if ahead is not None else here
        home = self.mission.start
        names = [n for n in self.get(bb.REMAINING) if n != home] + [home]
        avoid = [c for c in active_blocked(blocked, now) if c != here]  # the robot's own cell is not in its way
        planner, grid = self.mission.planner, self.mission.grid
        points = {n: self.mission.keypoints[n] for n in names}
        work = functools.partial(
            replan,
            grid,
            avoid,
            here,
            points,
            home,
            method=planner.tsp,
            seed=planner.seed,
            time_limit_s=planner.time_limit_s,
        )
        self.job = Job(work, now, modelled_replan_s(len(points), grid.free_cells))
        self.put(bb.PLANNER_JOB, self.job)

    def update(self) -> Status:
        self.command("stop")
        job, here, now = self.job, self.get(bb.CELL), self.get(bb.NOW_S)
        assert job is not None, "initialise submits the job"
        if not self.get(bb.ANSWERED):
            self.feedback_message = f"replanning: {(now - job.submitted_s) * 1000:.0f} ms"
            return Status.RUNNING
        self.put(bb.PLANNER_JOB, None)
        try:
            route = job.result()
        except PlanningError as exc:
            self.feedback_message = str(exc)
            return Status.FAILURE
        home = self.mission.start
        self.put(bb.EVENTS, [*self.get(bb.EVENTS), (now, "replan", ",".join(route.order))])
        reachable = [n for n in route.order if n != home]
        cut_off = [n for n in route.unreachable if n != home]
        if route.unreachable:
            self.put(bb.EVENTS, [*self.get(bb.EVENTS), (now, "unreachable", ", ".join(route.unreachable))])
        if not route.legs or (route.unreachable and not reachable):
            self.feedback_message = f"from {here} cannot reach {', '.join(route.unreachable)} with {self.cut} blocked"
            return Status.FAILURE
        self.put(bb.REMAINING, [*reachable, *cut_off, home])
        self.put(bb.LEG, list(route.legs[0].path))
        later = f"; later: {', '.join(cut_off)}" if cut_off else ""
        self.feedback_message = f"new order {' -> '.join(route.order)} ({route.length} cells){later}"
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        """Pre-empted: the answer is no longer wanted (the worker finishes on its own; nobody takes it)."""
        if new_status == Status.INVALID and self.job is not None and self.get(bb.PLANNER_JOB) is self.job:
            self.put(bb.PLANNER_JOB, None)
        super().terminate(new_status)


class RetryUntilTimeout(MissionBehaviour):
    """Every way is blocked: stay stopped and let the step run again (SUCCESS), until the time limit."""

    READS = (bb.NOW_S, bb.CELL, bb.FAULT)
    WRITES = (bb.MOTION,)
    PORTS = (tunable("timeout_s", "mission_timeout_s"),)
    NAME = "Retry until timeout"

    def update(self) -> Status:
        self.command("stop")
        fault = self.get(bb.FAULT)
        if fault:
            self.feedback_message = fault
            return Status.FAILURE
        limit = self.port("timeout_s")
        if self.get(bb.NOW_S) >= limit:
            self.feedback_message = f"every way blocked at {self.get(bb.CELL)} until the mission timeout ({limit:g} s)"
            return Status.FAILURE
        self.feedback_message = f"every way blocked at {self.get(bb.CELL)}: trying again"
        return Status.SUCCESS
