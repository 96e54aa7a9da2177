"""The tick loop: drivers -> SensorFrame -> blackboard -> tree -> /cmd/motion -> motors, then the record.

The runner is the only code that touches drivers. Time comes from the driver set's clock: the
simulator's jumps (runs go as fast as the CPU allows), a Pi's is real. Everything happens inside one
:class:`~btnav.runner.safety.MotionGuard`, so on every way out (success, failure, an exception, any
catchable terminating signal, a checkpoint or trace that cannot be written) the motors stop first, then
the last checkpoint and the trace's end line are written.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import Status

from btnav import __version__
from btnav import blackboard as bb
from btnav.behaviours import DEFAULT_RECOVERIES, Recovery
from btnav.behaviours.background import answer_ready
from btnav.drivers.base import DriverError, DriverSet
from btnav.drivers.clock import RealClock
from btnav.errors import CheckpointError, TraceWriteError, UsageError
from btnav.formats.mission import Mission
from btnav.formats.state import MissionState
from btnav.formats.trace import TraceWriter
from btnav.motion import STOP, Motion
from btnav.runner.checkpoint import Checkpointer
from btnav.runner.frame import FrameWriter, SensorFrame
from btnav.runner.report import EXIT_FAILED, EXIT_OK, RunResult, failure_reason
from btnav.runner.safety import MotionGuard, Stopped
from btnav.runner.truth import TruthJudge
from btnav.trees.mission import create_mission_tree, mission_visits

__all__ = ["Runner", "TickView", "trace_header"]


@dataclass
class TickView:
    """What a progress display or a live view sees after each tick."""

    tick: int
    now_s: float
    root: py_trees.behaviour.Behaviour
    result: RunResult
    frame: SensorFrame
    motion: Motion
    total_visits: int
    true_pose: list[float] | None = None  # the simulator's truth, as the trace records it; None on a robot
    world: Any = None  # the simulator's ground truth (for a live view's obstacles); None on a robot


class Runner:
    """Runs one mission on one driver set; :meth:`run` returns when it succeeds, fails or is stopped.

    ``resume`` is the checkpoint a resumed run starts from; ``start_s`` (at least its elapsed time) the
    mission time it goes on from. ``should_stop`` is polled once a tick (a live view's Stop button): a
    reason it returns ends the run as interrupted, exit 130. ``wall_clock_answers`` says when a replan's
    answer is taken (see ``behaviours/background.py``); each frame records it, so replay takes it there too.
    """

    def __init__(
        self,
        mission: Mission,
        drivers: DriverSet,
        *,
        hz: float = 20.0,
        max_time_s: float | None = None,
        trace: TraceWriter | None = None,
        on_tick: Callable[[TickView], None] | None = None,
        watchdog: bool = False,
        checkpoints: Checkpointer | None = None,
        resume: MissionState | None = None,
        start_s: float | None = None,
        checkpoint_every_cell: bool = False,
        recoveries: Sequence[Recovery] = DEFAULT_RECOVERIES,
        should_stop: Callable[[], str | None] | None = None,
        wall_clock_answers: bool | None = None,
    ) -> None:
        self.mission = mission
        self.drivers = drivers
        self.period_s = 1.0 / hz
        limit = mission.behaviour.mission_timeout_s
        self.max_time_s = limit if max_time_s is None else min(max_time_s, limit)
        self.trace = trace
        self.on_tick = on_tick
        self.watchdog = watchdog
        self.checkpoints = checkpoints
        self.checkpoint_every_cell = checkpoint_every_cell
        self.should_stop = should_stop
        #: Take a replan's answer when its worker is done (a robot), not when its modelled time has passed
        #: (a simulation, deterministic). Default: the former exactly when the clock is the wall clock.
        self.wall_clock_answers = (
            isinstance(drivers.clock, RealClock) if wall_clock_answers is None else wall_clock_answers
        )
        self.result = RunResult()
        self.totals: dict[str, int] = dict(resume.totals) if resume is not None else {}
        self.elapsed_s = max(resume.elapsed_s if resume is not None else 0.0, start_s or 0.0)
        self.resumed = resume is not None
        if resume is not None:
            bb.restore(mission, resume)
            bb.put(bb.NOW_S, self.elapsed_s)
            self.result.resumed_visits = len(resume.visited)
        else:
            bb.reset(mission)
        self.root = create_mission_tree(
            mission, resume.remaining if resume is not None else None, recoveries=recoveries
        )
        self.root.setup_with_descendants()
        self.visits = mission_visits(self.root)
        self.frames = FrameWriter()
        self._ticks = (0, 0)
        self._resumable = True  # an interruption (signal, disk full) leaves a checkpoint to resume from
        resumed_visits = resume.visited if resume is not None else ()
        self.judge = TruthJudge(mission, resumed=resumed_visits) if drivers.world is not None else None

    # --- checkpoints ------------------------------------------------------------------------------------

    def state(self, now_s: float, outcome: str | None = None) -> MissionState:
        """The progress so far, as a checkpoint records it."""
        visited, remaining = bb.get(bb.VISITED), bb.get(bb.REMAINING)
        if not visited and not remaining:  # not started: the tour the tree will follow
            remaining = self.visits.order
        return MissionState(
            mission_digest=self.mission.digest,
            mission_name=self.mission.name,
            visited=list(visited),
            remaining=list(remaining),
            cell=bb.get(bb.CELL),
            facing=bb.get(bb.FACING),
            elapsed_s=round(now_s, 6),
            blocked=dict(bb.get(bb.BLOCKED)),
            outcome=outcome,
            totals=self._counts(),
        )

    def checkpoint(self, now_s: float, outcome: str | None = None, durable: bool = True) -> None:
        """Save the progress to the checkpoint file (``durable``: fsynced against a power cut)."""
        if self.checkpoints is not None:
            self.checkpoints.save(self.state(now_s, outcome), durable)

    # --- the loop ---------------------------------------------------------------------------------------

    def run(self) -> RunResult:
        """Tick until the tree finishes, the time limit passes, a collision happens or the run is stopped.

        The first checkpoint is written before anything moves (a CheckpointError then means the
        checkpoint file cannot be used at all)."""
        d, result = self.drivers, self.result
        try:
            self.checkpoint(self.elapsed_s)
        except CheckpointError as exc:
            if self.checkpoints is not None:
                self.checkpoints.close()
            raise UsageError(
                f"--state {self.checkpoints.path if self.checkpoints else ''}: cannot keep checkpoints there ({exc})"
            ) from None
        t0 = d.clock.now_s() - self.elapsed_s  # mission time goes on across a resume
        zero = self._read(d.encoders.ticks, "encoders", set())
        base = (zero[0], zero[1]) if zero is not None else (0, 0)
        reason, now = "interrupted", self.elapsed_s
        with MotionGuard(d.motors, watchdog_s=3 * self.period_s if self.watchdog else None) as guard:
            try:
                reason, now = self._loop(guard, t0, base)
            except Stopped as exc:
                result.status, reason, result.exit_code = "interrupted", exc.reason, exc.exit_code
                now = max(now, result.time_s)
            finally:
                guard.shutting_down()
                d.motors.stop()
                bb.put(bb.MOTION, STOP)
                self._finish(reason, max(now, result.time_s))
        return result

    def _loop(self, guard: MotionGuard, t0: float, base: tuple[int, int]) -> tuple[str, float]:
        d, result = self.drivers, self.result
        i = 0
        while True:
            now = d.clock.now_s() - t0
            frame = self._sense(now, base)
            # The truth the tick decides on: a stop it commands may carry the robot off at once (a kidnap
            # waits for the robot to stand), and a claim made while it still stood there was true.
            truth = d.world.pose_rc() if d.world is not None else None
            self.frames.write(frame)
            cell, visits, events = bb.get(bb.CELL), len(bb.get(bb.VISITED)), len(bb.get(bb.EVENTS))
            self.root.tick_once()
            motion = bb.get(bb.MOTION)
            d.motors.apply(motion)
            guard.feed()
            i += 1
            result.ticks, result.time_s = i, now
            moved = bb.get(bb.CELL) != cell
            if moved:
                result.cells_travelled += 1
            visited_now = len(bb.get(bb.VISITED)) != visits
            if self.judge is not None and truth is not None:
                self._judge(visits, truth)
            try:
                if self.trace is not None:
                    self._record(frame, motion, events, truth)
                    if visited_now:
                        self.trace.flush()
                if visited_now:
                    self.checkpoint(now)
                elif moved and self.checkpoint_every_cell:
                    self.checkpoint(now, durable=False)  # a real robot resumes where it stands
            except (TraceWriteError, CheckpointError) as exc:
                return f"stopped: {exc}", now
            if self.on_tick is not None:
                world = d.world
                self.on_tick(
                    TickView(
                        i, now, self.root, result, frame, motion, len(self.visits.children), _rounded(truth), world
                    )
                )
            if (reason := self._finished(now)) is not None:
                return reason, now
            if self.should_stop is not None and (why := self.should_stop()):
                raise Stopped(why, 130)
            d.clock.wait_until(t0 + self.elapsed_s + i * self.period_s)

    def _read(self, read: Callable[[], Any], sensor: str, failing: set[str]) -> Any:
        """One sensor reading; a DriverError is None, a counted fault, and ``sensor`` in ``failing``."""
        try:
            return read()
        except DriverError:
            self.result.sensor_faults += 1
            failing.add(sensor)
            return None

    def _sense(self, now: float, base: tuple[int, int]) -> SensorFrame:
        d, failing = self.drivers, set[str]()
        raw = self._read(d.encoders.ticks, "encoders", failing)
        if raw is not None:
            self._ticks = (raw[0] - base[0], raw[1] - base[1])
        heading = self._read(d.compass.heading_deg, "compass", failing)
        range_cm = self._read(d.rangefinder.range_cm, "range", failing)
        answered = answer_ready(bb.get(bb.PLANNER_JOB), now, self.wall_clock_answers)
        return SensorFrame(now, heading, range_cm, self._ticks, frozenset(failing), answered)

    def _finished(self, now: float) -> str | None:
        """Why the run ends after this tick, or None while it goes on."""
        status, world = self.root.status, self.drivers.world
        if status == Status.SUCCESS:
            self.result.status, self.result.exit_code = "success", EXIT_OK
            return "every key point visited and home"
        if status == Status.FAILURE:
            self._resumable = False
            return failure_reason(self.root)
        if world is not None and world.collided:
            self._resumable = False
            return f"collision at {world.cell()}"
        if now >= self.max_time_s:
            self._resumable = now < self.mission.behaviour.mission_timeout_s  # only --max-time can be resumed
            return self._timeout_reason(now)
        return None

    def _timeout_reason(self, now: float) -> str:
        """Why the time ran out: the limit, where the robot was, and what it last could not reach."""
        reason = f"out of time after {now:.1f} s (limit {self.max_time_s:g} s) at {bb.get(bb.CELL)}"
        cut_off = [e[2] for e in bb.get(bb.EVENTS) if e[1] == "unreachable"]
        return f"{reason}; could not reach {cut_off[-1]}" if cut_off else reason

    # --- the record -------------------------------------------------------------------------------------

    def _record(
        self, frame: SensorFrame, motion: Motion, events_before: int, truth: tuple[float, float, float] | None
    ) -> None:
        trace = self.trace
        assert trace is not None
        tip = self.root.tip()
        trace.tick(
            {
                "type": "tick",
                **frame.to_json(),
                "cell": list(bb.get(bb.CELL)),
                "pose": self._believed_pose(),
                "pose_sd_cm": round(bb.get(bb.POSE_SD_CM), 2),
                "true_pose": _rounded(truth),
                "cmd": str(motion),
                "tip": tip.name if tip is not None else None,
                "msg": tip.feedback_message if tip is not None else "",
            }
        )
        for t, kind, detail in bb.get(bb.EVENTS)[events_before:]:
            trace.write({"type": "event", "i": trace.next_i - 1, "t": round(t, 6), "kind": kind, "detail": detail})

    def _believed_pose(self) -> list[float]:
        """Where the robot believes it is: [row, col, theta_deg] in cells, cell (r, c) centred at (r, c)."""
        row, col, theta = bb.get(bb.POSE)
        return [round(row, 4), round(col, 4), round(theta, 2)]

    def _judge(self, visits_before: int, truth: tuple[float, float, float]) -> None:
        """Show the truth judge this tick's belief and the simulator's truth (the visits just marked)."""
        assert self.judge is not None
        believed_r, believed_c, _ = self._believed_pose()
        true_r, true_c, _ = truth
        newly = bb.get(bb.VISITED)[visits_before:]
        self.judge.observe((believed_r, believed_c), (true_r, true_c), bb.get(bb.CELL), newly)

    def _counts(self) -> dict[str, int]:
        """This run's counters added to those of the runs it resumes."""
        events = [e[1] for e in bb.get(bb.EVENTS)]
        r = self.result
        mine = {
            "ticks": r.ticks,
            "cells_travelled": r.cells_travelled,
            "replans": events.count("replan"),
            "obstacle_waits": events.count("wait"),
            "sensor_faults": r.sensor_faults,
            "collisions": self.drivers.world.collisions if self.drivers.world is not None else 0,
        }
        return {k: self.totals.get(k, 0) + v for k, v in mine.items()}

    def _finish(self, reason: str, now: float) -> None:
        """After the motors stopped: the report, the last checkpoint, the trace's end line."""
        r = self.result
        r.reason = reason
        this_run = {"ticks": r.ticks, "time_s": round(now - self.elapsed_s, 3), "cells_travelled": r.cells_travelled}
        counts = self._counts()
        r.ticks, r.cells_travelled = counts["ticks"], counts["cells_travelled"]
        r.replans, r.obstacle_waits = counts["replans"], counts["obstacle_waits"]
        r.sensor_faults, r.collisions = counts["sensor_faults"], counts["collisions"]
        r.time_s = now
        r.this_run = this_run if self.resumed else None
        r.visited = list(bb.get(bb.VISITED))
        r.final_cell = list(bb.get(bb.CELL))
        if self.judge is not None:  # on the simulator success means the truth, not the belief
            r.truth = self.judge.truth().as_json()
            status = r.status
            r.status, r.reason = self.judge.verdict(r.status, r.reason)
            if r.status != status:
                r.exit_code, self._resumable = EXIT_FAILED, False
        outcome = r.status if r.status == "success" or not self._resumable else None
        try:
            self.checkpoint(now, outcome if r.status != "interrupted" else None)
        except CheckpointError as exc:
            r.reason = f"{reason}; {exc}"
        if self.checkpoints is not None:
            self.checkpoints.close()
        if self.trace is not None:
            try:
                self.trace.write({"type": "end", "cmd": str(STOP), "report": r.as_json()})
                self.trace.close()
            except TraceWriteError as exc:
                r.reason = f"{r.reason}; {exc}"


def trace_header(
    mission: Mission, scenario: str | None, seed: int, hz: float, driver: str, resume: MissionState | None = None
) -> dict[str, Any]:
    """The first line of a trace: enough to know what ran, and to replay it."""
    return {
        "mission": str(Path(mission.path).resolve()) if mission.path else None,  # replay works from anywhere
        "mission_name": mission.name,
        "digest": mission.digest,
        "scenario": str(Path(scenario).resolve()) if scenario else None,
        "seed": seed,
        "hz": hz,
        "driver": driver,
        "version": __version__,
        "resume": resume.to_json() if resume is not None else None,
    }


def _rounded(truth: tuple[float, float, float] | None) -> list[float] | None:
    """The simulator's truth as traces record it: [row, col, theta_deg] in cells; None on a robot."""
    if truth is None:
        return None
    r, c, theta = truth
    return [round(r, 4), round(c, 4), round(theta, 2)]
