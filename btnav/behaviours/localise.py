"""Where the robot is: the particle filter at the head of the tree, and relocalising when it is unsure.

``Localise`` runs every tick before any step (py_trees' data-gathering idiom): it feeds the frame's
encoder ticks, compass heading and range to a :class:`~btnav.localization.ParticleFilter`, so odometry is
integrated in one place and no tick is lost between a stop and the next drive (coasting included), and
every turn in place is a sonar sweep for free. It writes the belief for every other behaviour:
``/robot/pose``, ``/robot/pose_sd_cm``, ``/robot/cell`` and ``/robot/offset_cm`` follow from it, with
the compass bias, how well the map fits, whether the map explains the reading ahead, and the measured
speed and turn rate.

``Relocalise`` (at the start of every step) stops and sweeps a full turn when the belief is spread wider
than ``behaviour.relocalise_sd_cm`` or the readings have stopped fitting the map (after a kidnap, say);
it first asks ``Localise`` to spread the belief over the cells around. When even sweeps do not bring the
belief back, the mission fails with a reason: a robot that does not know where it is must not claim
key points.
"""

from __future__ import annotations

import math
from typing import Any

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours.base import (
    CLAIM_NATS,
    EDGE_MARGIN_CELLS,
    EXPLAINED_MIN,
    TURN_READS,
    TURN_WRITES,
    MissionBehaviour,
    claim_gaps,
    confirmed,
    fix_limit_cm,
    leash_at,
    spread_gaps,
    surely_in_cell,
)
from btnav.behaviours.geometry import active_blocked, fixing_cell, sees_wall_along
from btnav.behaviours.ports import tunable
from btnav.behaviours.turning import TURN_PORTS, Turner, TurnState
from btnav.formats.mission import Mission
from btnav.localization import LocalizationParams, MotionNoise, ParticleFilter, PoseEstimate, RangeNoise
from btnav.motion import STOP
from btnav.planning.astar import astar
from btnav.planning.grid import Cell

__all__ = ["LOST_FIT", "Localise", "Relocalise", "make_filter"]

#: Readings fit this badly (the filter's fast / slow average), or this many readings in a row the map
#: contradicts (longer than any wall the belief puts ahead: no person does that), for LOST_S: the robot
#: has lost itself (carried off, pushed, or its odometry wrong).
LOST_FIT = 0.5
LOST_STREAK = 4
LOST_S = 1.0
#: A relocalisation after a kidnap spreads the belief this far around the estimate (cells) ...
SPREAD_RADIUS_CELLS = 1.5
#: ... twice as far when the map stops fitting again within this long (s), up to this far (cells).
LOST_AGAIN_S = 60.0
SPREAD_MAX_CELLS = 6.0
#: Sweeps a relocalisation may take before it gives up, by why it sweeps (see :class:`Relocalise`).
SWEEPS = {"lost": 3, "goal": 2, "across": 1}
#: Trips to fetch a fix a visit may take before an unsure arrival fails (see :class:`Relocalise`).
DETOURS = 2
#: A fix on an axis this recent (cm driven since) is what a trip to fetch one came for.
FRESH_FIX_CELLS = 0.5
#: The seed of the filter's random numbers: the same frames rebuild the same belief (replay).
SEED = 0
#: A reading the map explains is a position fix when the map put the wall within an interval this narrow
#: (a wall met squarely; a cone grazing a wall or slipping past a corner fits almost anywhere).
FIX_WIDTH_CM = 10.0
#: ... and no further than this: beyond, the HC-SR04's error (the paper: unreliable past 1 m) is a large
#: share of a cell, and a reading a whole cell off may still fit best.
FIX_RANGE_CM = 150.0
#: ... and only along the axis the beam runs within this of: a wall met squarely by a beam further off its
#: axis may be the other axis's wall (a beam at 45 deg to a side wall says nothing of how far along it).
FIX_AXIS_DEG = 30.0
#: The believed cell changes once the estimate is this far past its edge: a belief that hovers on a
#: boundary does not flicker between two cells.
CELL_HYSTERESIS_CM = 2.0
#: The measured speed and turn rate are smoothed over about this long.
SPEED_S = 0.25
#: How far one stop's roll-on moves the learned roll-on (a running average over a few stops).
ROLL_GAIN = 0.3


def edge_words(edge_nats: tuple[float, float] | None) -> str:
    """What ``/robot/edge_nats`` stands against a claim, in words ("" when nothing)."""
    weak = [(axis, n) for axis, n in zip(("rows", "columns"), edge_nats or ()) if n < CLAIM_NATS]
    return "".join(f", the readings do not rule out the next cell along the {a} ({n:.0f} nats)" for a, n in weak)


def make_filter(mission: Mission) -> ParticleFilter:
    """The particle filter for ``mission``'s map, bearings, wheels and sensor."""
    b = mission.bearings
    params = LocalizationParams(
        motion=MotionNoise(track_cm=mission.robot.track_width_cm),
        range=RangeNoise(median_of=mission.drivers.rangefinder.queue_len),
    )
    return ParticleFilter(
        mission.grid.blocked,
        mission.cell_size_cm,
        [b.forward, b.right, b.backward, b.left],
        mission.ticks_per_cell / mission.cell_size_cm,
        params,
        cone_deg=mission.robot.ultrasonic_cone_deg,
        seed=SEED,
    )


class Localise(MissionBehaviour):
    """Always SUCCESS: the frame into the filter, the belief onto the blackboard."""

    READS = (
        bb.NOW_S,
        bb.TICKS,
        bb.HEADING_DEG,
        bb.RANGE_CM,
        bb.FAILING,
        bb.CELL,
        bb.POSE,
        bb.SPREAD_CELLS,
        bb.MOTION,
        bb.SPEED_CM_S,
        bb.TURN_RATE_DEG_S,
        bb.ROLL_CM,
        bb.FIX_CM,
        bb.FIX_LEASH,
        bb.BLOCKED,
    )
    WRITES = (
        bb.POSE,
        bb.POSE_SD_CM,
        bb.POSE_SD_RC_CM,
        bb.POSE_FIT,
        bb.COMPASS_BIAS_DEG,
        bb.CELL,
        bb.OFFSET_CM,
        bb.RANGE_EXPECTED_CM,
        bb.RANGE_EXPLAINED,
        bb.SPREAD_CELLS,
        bb.SPEED_CM_S,
        bb.TURN_RATE_DEG_S,
        bb.LOST_S,
        bb.RANGE_USED,
        bb.ROLL_CM,
        bb.FIX_CM,
        bb.EDGE_NATS,
    )

    NAME = "Localise"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.filter: ParticleFilter | None = None
        self.readings = 0
        self.last: tuple[float, tuple[int, int], float] | None = None  # (time, ticks, heading) a tick ago
        self.lost_since: float | None = None
        self.spread_s: float | None = None  # when the belief was last spread for a relocalisation
        self.contradicted = 0  # readings in a row that the map contradicted
        self.last_action = "stop"
        self.rolling: tuple[int, int] | None = None  # the counts when the motors last stopped from a drive
        self.last_ticks: tuple[int, int] | None = None
        self.key_cells = frozenset(self.mission.keypoints.values())
        self.edge_for: tuple[Any, ...] | None = None  # what /robot/edge_nats was last weighed for

    def update(self) -> Status:
        now = self.get(bb.NOW_S)
        f = self.filter
        if f is None:  # the first tick (of a run or a resumed run): where the blackboard says the robot is
            f = self.filter = make_filter(self.mission)
            r, c = self.get(bb.CELL)
            f.reset(float(r), float(c), self.get(bb.POSE)[2])
        spread = self.get(bb.SPREAD_CELLS)
        if spread is not None:
            f.spread(spread)
            self.spread_s = now
            self.put(bb.SPREAD_CELLS, None)
            self.lost_since = None
            self.contradicted = 0
        failing = self.get(bb.FAILING)
        ticks = None if "encoders" in failing else self.get(bb.TICKS)
        heading = self.get(bb.HEADING_DEG)
        reading = self.get(bb.RANGE_CM)
        motion = self.get(bb.MOTION)  # what the motors ran at since the last tick
        f.update(now, ticks, heading, reading, motion.mean_pwm, motion.action == "forward")
        est = f.estimate()
        self.put(bb.POSE, (est.row, est.col, est.theta_deg))
        self.put(bb.POSE_SD_CM, est.sd_cm)
        var_row, var_col, _ = est.cov_cm2
        self.put(bb.POSE_SD_RC_CM, (math.sqrt(max(var_row, 0.0)), math.sqrt(max(var_col, 0.0))))
        self.put(bb.POSE_FIT, est.fit)
        self.put(bb.COMPASS_BIAS_DEG, est.bias_deg)
        cell, (r, c) = est.cell, self.get(bb.CELL)
        size = self.mission.cell_size_cm
        beyond = max(abs(est.row - r), abs(est.col - c)) - 0.5  # cells past the edge of the believed cell
        if cell != (r, c) and beyond * size > CELL_HYSTERESIS_CM and self.mission.grid.is_free(cell):
            self.put(bb.CELL, cell)  # (an estimate in a wall keeps the last free cell)
            r, c = cell
        self.put(bb.OFFSET_CM, ((est.row - r) * size, (est.col - c) * size))
        self._ahead(f, reading, est.theta_deg)
        self.put(bb.RANGE_USED, f.readings)
        self._speeds(now, ticks, est.theta_deg)
        self._roll(motion.action, ticks)
        if f.aliased is not None and self._people_near(now):
            f.aliased = None  # the readings that raised it may be theirs: a map a cell off explains them too
        lost = est.fit < LOST_FIT or self.contradicted >= LOST_STREAK or f.aliased is not None
        # Lost for LOST_S within LOST_AGAIN_S of a relocalisation, the robot stays lost until it is spread
        # again: a belief that settled on a wrong place explains what it sees there (and the walls it meets
        # as people), and may fit once more on its own while the tree is busy going round an obstacle.
        latched = (
            self.lost_since is not None
            and now - self.lost_since >= LOST_S
            and self.spread_s is not None
            and now - self.spread_s < LOST_AGAIN_S
        )
        self.lost_since = (self.lost_since or now) if lost or latched else None
        self.put(bb.LOST_S, 0.0 if self.lost_since is None else now - self.lost_since)
        self._edge(f, est)
        self.feedback_message = (
            f"at ({est.row:.2f}, {est.col:.2f}) facing {est.theta_deg:.0f}°, ± {est.sd_cm:.0f} cm, "
            f"compass bias {est.bias_deg:+.1f}°, fit {est.fit:.2f}"
        )
        return Status.SUCCESS

    def _edge(self, f: ParticleFilter, est: PoseEstimate) -> None:
        """``/robot/edge_nats``: in a key point's cell, once nothing else stands against a claim there, how
        well the readings of the driving a claim may rest on rule out the cells next door (None elsewhere,
        and when a claim fails anyway: weighing costs most of a millisecond). Weighed again on each new
        reading, and when the belief moves a centimetre."""
        cell = self.get(bb.CELL)
        offset, sd_rc, fix_cm = self.get(bb.OFFSET_CM), self.get(bb.POSE_SD_RC_CM), self.get(bb.FIX_CM)
        leash = leash_at(self.get(bb.FIX_LEASH), cell)
        lost_s = self.get(bb.LOST_S)
        if cell not in self.key_cells or not surely_in_cell(self.mission, offset, sd_rc, lost_s, fix_cm, leash):
            self.edge_for = None
            self.put(bb.EDGE_NATS, None)
            return
        size = self.mission.cell_size_cm
        key = (cell, f.readings, leash, round(est.row * size), round(est.col * size))
        if key != self.edge_for:
            self.edge_for = key
            self.put(bb.EDGE_NATS, self._edge_nats(f, cell, leash))

    def _edge_nats(self, f: ParticleFilter, cell: Cell, leash_cm: float) -> tuple[float, float]:
        """The edge check's nats per axis: the readings of all the driving a claim may rest on; on the way back
        from a trip for a fix (``leash_cm``), no more than the readings of the last ``FIX_CELLS`` allow, plus
        ``CLAIM_NATS``. The trip's fix, shifted with the whole way back, only tests where the way began: the
        wheels may have slipped since, and readings near the key point that favour the cell next door by
        20 : 1 say so (a budget robot's trip return, 44 cm off, outweighed them with its fix)."""
        fresh = fix_limit_cm(self.mission)
        if not leash_cm:
            return f.edge_nats(cell[0], cell[1], EDGE_MARGIN_CELLS, fresh)
        whole, recent = f.edge_nats_within(
            cell[0], cell[1], EDGE_MARGIN_CELLS, (fix_limit_cm(self.mission, leash_cm), fresh)
        )
        return (min(whole[0], recent[0] + 2.0 * CLAIM_NATS), min(whole[1], recent[1] + 2.0 * CLAIM_NATS))

    def _people_near(self, now_s: float) -> bool:
        """Whether obstacles the robot waits for or goes round (``/mission/blocked``) stand in or next to its
        cell on two sides or more: people round it. One alone may be a wall the belief misplaces, which is
        what a robot carried a cell sees, and what the alias check is there to find."""
        r, c = self.get(bb.CELL)
        near = [b for b in active_blocked(self.get(bb.BLOCKED), now_s) if max(abs(b[0] - r), abs(b[1] - c)) <= 1]
        return len(near) >= 2

    def _ahead(self, f: ParticleFilter, reading: float | None, theta_deg: float) -> None:
        """Whether the static map explains the reading ahead (a position fix, along the axis the beam runs
        along at ``theta_deg``) or not (an obstacle)."""
        if f.readings != self.readings:  # the filter used this very reading: reuse its figures
            self.readings = f.readings
            self.put(bb.RANGE_EXPECTED_CM, f.nearest_last)
            self.put(bb.RANGE_EXPLAINED, f.explained_last)
            off_rows = abs((theta_deg + 90.0) % 180.0 - 90.0)  # degrees between the beam and the rows' axis
            along = 0 if off_rows <= FIX_AXIS_DEG else 1 if off_rows >= 90.0 - FIX_AXIS_DEG else None
            if (
                f.explained_last >= EXPLAINED_MIN
                and f.width_last <= FIX_WIDTH_CM
                and reading is not None
                and reading <= FIX_RANGE_CM
                and along is not None
            ):  # a wall met squarely, near enough to say where the robot is to a few cm: a fix of that axis
                rows, cols = self.get(bb.FIX_CM)
                self.put(bb.FIX_CM, (0.0, cols) if along == 0 else (rows, 0.0))
            elif f.contradicted_last:  # the map says the belief is wrong: no fix stands until the next one
                self.put(bb.FIX_CM, (math.inf, math.inf))
            self.contradicted = self.contradicted + 1 if f.contradicted_last else 0
        elif reading is None or reading >= self.mission.behaviour.obstacle_range_cm:
            self.put(bb.RANGE_EXPLAINED, 1.0)  # nothing the robot would stop for
        else:
            expected, explained = f.ahead(reading)
            self.put(bb.RANGE_EXPECTED_CM, expected)
            self.put(bb.RANGE_EXPLAINED, explained)

    def _speeds(self, now: float, ticks: tuple[int, int] | None, theta: float) -> None:
        """Wheel speed (cm/s, from the encoders) and turn rate (deg/s, from the belief), smoothed; the distance
        driven counts toward ``/robot/fix_cm``."""
        if ticks is None:
            return
        last, self.last = self.last, (now, ticks, theta)
        if last is None or now <= last[0]:
            return
        dt = now - last[0]
        k = 1.0 / (self.mission.ticks_per_cell / self.mission.cell_size_cm)
        driven = 0.5 * (ticks[0] - last[1][0] + ticks[1] - last[1][1]) * k
        rows, cols = self.get(bb.FIX_CM)
        self.put(bb.FIX_CM, (rows + abs(driven), cols + abs(driven)))
        speed = driven / dt
        rate = ((theta - last[2] + 180.0) % 360.0 - 180.0) / dt
        a = min(1.0, dt / SPEED_S)
        self.put(bb.SPEED_CM_S, self.get(bb.SPEED_CM_S) + a * (speed - self.get(bb.SPEED_CM_S)))
        self.put(bb.TURN_RATE_DEG_S, self.get(bb.TURN_RATE_DEG_S) + a * (rate - self.get(bb.TURN_RATE_DEG_S)))

    def _roll(self, action: str, ticks: tuple[int, int] | None) -> None:
        """How far the robot rolls on after a drive stops (the encoders count it, until they stand still for
        a tick): Drive stops that much early."""
        if ticks is None:
            self.rolling = None
        elif action == "stop" and self.last_action == "forward" and self.last_ticks is not None:
            self.rolling = self.last_ticks  # the counts when the stop was given
        elif self.rolling is not None and (action != "stop" or ticks == self.last_ticks):
            if action == "stop":
                k = self.mission.cell_size_cm / self.mission.ticks_per_cell
                rolled = 0.5 * (ticks[0] - self.rolling[0] + ticks[1] - self.rolling[1]) * k
                self.put(bb.ROLL_CM, self.get(bb.ROLL_CM) + ROLL_GAIN * (rolled - self.get(bb.ROLL_CM)))
            self.rolling = None
        self.last_ticks = ticks
        self.last_action = action


class Relocalise(MissionBehaviour):
    """SUCCESS at once when the robot knows where it is well enough for what comes next; else stop, spread
    the belief if the map no longer fits, and sweep full turns until it does.

    Four reasons to sweep, each with its own number of sweeps before it gives up (:data:`SWEEPS`; a trip's
    ``fix``, one):

    - ``lost``: the map stopped fitting the readings (a kidnap, a push): FAILURE with the reason after
      the sweeps, as the robot is not where the map says it could be;
    - ``goal``: at the leg's end, near the centre, but not surely in the cell: after the sweeps (at once
      when its spread is too wide along an axis no wall here faces) a trip to fetch a fix: the leg becomes
      the way to the nearest cell that sees a wall along those axes (``fixing_cell``), and from there back,
      so that only the short way back is driven on the wheels alone; FAILURE with the reason once
      ``DETOURS`` trips did not do, as a visit it cannot be sure of must not be claimed;
    - ``fix``: on such a trip, at the cell it went to, without a fresh fix along the axes it came for: one
      sweep, then back to the key point whatever it found;
    - ``across``: the spread across the way ahead is too wide to hold the centre line: after the sweeps the
      robot drives on by what it has (nothing within the sensor's reach to narrow it, and so nothing
      near to run into), and no more sweeps for that in this cell (``/robot/swept_at``).
    """

    READS = (
        bb.NOW_S,
        bb.POSE_SD_CM,
        bb.POSE_SD_RC_CM,
        bb.SWEPT_AT,
        bb.LOST_S,
        bb.FIX_CM,
        bb.EDGE_NATS,
        bb.CELL,
        bb.LEG,
        bb.OFFSET_CM,
        bb.EVENTS,
        *TURN_READS,
    )
    WRITES = (bb.SPREAD_CELLS, bb.FAULT, bb.EVENTS, bb.LEG, bb.SWEPT_AT, bb.FIX_CM, bb.FIX_LEASH, *TURN_WRITES)

    PORTS = (*TURN_PORTS, tunable("relocalise_sd_cm", "relocalise_sd_cm"))
    NAME = "Relocalise"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.sweeps = 0
        self.turned = 0.0
        self.last_theta: float | None = None
        self.turner: Turner | None = None
        self.kind = ""  # why the sweep under way was started
        # A trip to fetch a fix: (the cell that sees the walls, the leg's end to come back to), and
        # how many this visit took (kept across the steps of a visit, unlike the sweeps).
        self.trip: tuple[Cell, Cell] | None = None
        self.trips = 0
        self.trip_swept = False  # the trip's one sweep at its cell has begun
        self.carried_cm = 0.0  # the leash of an earlier trip to the same key point, and this one's way out
        self.finding = False  # the belief was spread since the map stopped fitting, and has not narrowed yet
        self.unfit = False  # the last sweep for "lost" began with the map not fitting the readings
        self.last_lost_s: float | None = None  # when the belief was last spread for a misfit, and how far
        self.radius = SPREAD_RADIUS_CELLS
        # The sweep is over (why, in words): it turns on for this one tick and stops on the next, so that a
        # claim it allows is made while the robot still turns where it swept. Stopped first, the claim
        # would come a tick after the robot stands, when it may have been carried off (a kidnap, a push):
        # nothing the sweep read could tell.
        self.over: str | None = None

    def needed(self) -> tuple[str, str] | None:
        """Why the robot must find itself again, as (kind, words), or None."""
        if self.get(bb.LOST_S) >= LOST_S:
            return "lost", "the map stopped fitting the readings"
        sd = self.get(bb.POSE_SD_CM)
        if self.finding and sd > self.port("relocalise_sd_cm"):  # the sweep after the spread did not narrow it
            return "lost", f"still ± {sd:.0f} cm since the map stopped fitting the readings"
        self.finding = False
        run = self.run_from_here()
        leg, here = self.get(bb.LEG), self.get(bb.CELL)
        if self.trip is not None and here == self.trip[0] and run is None:
            return "fix", f"fetching a fix at {here}"
        if self.trip is None and leg and here == leg[-1]:
            # At the leg's end: unsure with nothing left to drive, or with a belief the map has not confirmed
            # (driving on to the centre would not confirm it).
            offset, sd_rc, fix_cm, lost_s = (
                self.get(bb.OFFSET_CM),
                self.get(bb.POSE_SD_RC_CM),
                self.get(bb.FIX_CM),
                self.get(bb.LOST_S),
            )
            leash = leash_at(self.get(bb.FIX_LEASH), here)
            unsure = not surely_in_cell(self.mission, offset, sd_rc, lost_s, fix_cm, leash, self.get(bb.EDGE_NATS))
            if unsure and (run is None or not confirmed(self.mission, lost_s, fix_cm, leash)):
                why = f"not surely in {here}, the leg's end: ± {max(sd_rc):.0f} cm, {max(fix_cm):.0f} cm since a fix"
                return "goal", why + edge_words(self.get(bb.EDGE_NATS))
        if run is None:
            return None
        across = self.too_wide_across(run[1])
        if across is not None:
            return "across", f"± {across:.0f} cm across the way {run[1]}: too wide to hold its centre line"
        return None

    def unsure_axes(self, spread_only: bool = False) -> tuple[int, ...]:
        """The axes (0: rows, 1: columns) along which the belief falls short of a claim, the widest first;
        ``spread_only``: only those where its spread does (not a fix too long ago, which a sweep mends)."""
        sd_rc, offset = self.get(bb.POSE_SD_RC_CM), self.get(bb.OFFSET_CM)
        leash = leash_at(self.get(bb.FIX_LEASH), self.get(bb.CELL))
        gaps = (
            spread_gaps(self.mission, offset, sd_rc)
            if spread_only
            else claim_gaps(self.mission, offset, sd_rc, self.get(bb.FIX_CM), leash, self.get(bb.EDGE_NATS))
        )
        return tuple(sorted((a for a in (0, 1) if gaps[a]), key=lambda a: -sd_rc[a]))

    def fetch_fix(self) -> bool:
        """At the leg's end, unsure: make the leg the way to the nearest cell that sees a wall along the
        axes the belief is unsure of (True), or False when no trip is left or no such cell is near."""
        here = self.get(bb.CELL)
        axes = self.unsure_axes() or (0, 1)
        target = fixing_cell(self.mission.grid, here, axes) if self.trips < DETOURS else None
        path = None if target is None else astar(self.mission.grid, here, target)
        if target is None or path is None:
            return False
        self.trips += 1
        self.trip = (target, here)
        self.trip_swept = False
        # Back from an earlier trip, the axis that one fixed is driven on the wheels alone out and back again:
        # its leash goes on, or the second trip would throw away what the first one fetched.
        earlier = leash_at(self.get(bb.FIX_LEASH), here)
        self.carried_cm = earlier + (len(path) - 1) * self.mission.cell_size_cm if earlier else 0.0
        self.put(bb.LEG, path)
        self.note(f"unsure at {here}: fetching a fix at {target}, {len(path) - 1} cells away")
        return True

    def trip_back(self) -> None:
        """The trip's fix is fetched (or swept for): the leg back to where it started."""
        assert self.trip is not None
        here, goal = self.get(bb.CELL), self.trip[1]
        self.trip = None
        path = astar(self.mission.grid, here, goal) or [here]
        self.put(bb.LEG, path)
        self.put(bb.FIX_LEASH, (goal, self.carried_cm + (len(path) - 1) * self.mission.cell_size_cm))
        self.note(f"back from {here} to {goal} with a fix")

    def follow_trip(self) -> None:
        """A trip to fetch a fix that the leg no longer follows (a replan) is over, and so is the leash of
        one that came back once the leg leads elsewhere; at its cell, with a fresh fix on both axes, a trip
        turns back."""
        leg = self.get(bb.LEG)
        leash = self.get(bb.FIX_LEASH)
        if leash is not None and (not leg or leg[-1] != leash[0]):
            self.put(bb.FIX_LEASH, None)
        if self.trip is None:
            return
        if not leg or leg[-1] != self.trip[0]:
            self.trip = None
            return
        fresh = FRESH_FIX_CELLS * self.mission.cell_size_cm
        if self.get(bb.CELL) == self.trip[0] and max(self.get(bb.FIX_CM)) <= fresh:
            self.trip_back()

    def spread_radius(self) -> float:
        """How far to spread the belief for a relocalisation: ``SPREAD_RADIUS_CELLS``, twice as far each time
        the map stops fitting again within ``LOST_AGAIN_S`` of the last (the sweep settled on a wrong place:
        the robot is further off than a kidnap of one cell), up to ``SPREAD_MAX_CELLS``."""
        now = self.get(bb.NOW_S)
        again = self.last_lost_s is not None and now - self.last_lost_s < LOST_AGAIN_S
        self.radius = min(2.0 * self.radius, SPREAD_MAX_CELLS) if again else SPREAD_RADIUS_CELLS
        self.last_lost_s = now
        return self.radius

    def nothing_to_sweep_for(self, here: Cell) -> bool:
        """At a leg's end, an axis that no wall faces ``here`` along (a sweep would meet nothing squarely
        there) and that the claim lacks: before the first sweep, the belief too wide along it (a fix too long
        ago alone, a clean sweep mends); after any, the readings not ruling out the next cell along it
        (``/robot/edge_nats``, weighed once the sweep confirmed the belief)."""
        edge = self.get(bb.EDGE_NATS)
        weak = {a for a in (0, 1) if edge is not None and edge[a] < CLAIM_NATS}
        wide = weak.union(self.unsure_axes(spread_only=True) if self.sweeps == 0 else ())
        return bool(wide) and not any(sees_wall_along(self.mission.grid, here, a) for a in wide)

    def note(self, words: str) -> None:
        """An event of the mission's log."""
        self.put(bb.EVENTS, [*self.get(bb.EVENTS), (self.get(bb.NOW_S), "relocalise", words)])

    def initialise(self) -> None:
        self.sweeps = 0
        self.turner = None
        self.over = None

    def update(self) -> Status:
        if self.turner is None:
            self.follow_trip()
            need = self.needed()
            if need is None:
                self.feedback_message = f"position known to ± {self.get(bb.POSE_SD_CM):.0f} cm"
                return Status.SUCCESS
            kind, why = need
            here = self.get(bb.CELL)
            spent = self.trip_swept if kind == "fix" else self.sweeps >= SWEEPS[kind]  # a trip sweeps once
            if kind == "goal" and (spent or self.nothing_to_sweep_for(here)) and self.fetch_fix():
                self.feedback_message = f"{why}: fetching a fix at {self.get(bb.LEG)[-1]}"
                return Status.SUCCESS
            if spent:
                if kind == "across" or kind == "lost" and not self.unfit and self.get(bb.LOST_S) < LOST_S:
                    # The map fits (the last sweep was for a belief still wide, not for a misfit), but the
                    # sweeps could not narrow it: nothing within reach says more here, and nothing near to
                    # run into; the claims and the way ahead will ask again.
                    self.put(bb.SWEPT_AT, here)
                    self.finding = False
                    self.feedback_message = f"still {why} after {self.sweeps} sweeps: driving on"
                    return Status.SUCCESS
                if kind == "fix":
                    self.trip_back()
                    self.feedback_message = f"swept at {here} for a fix: back to the key point"
                    return Status.SUCCESS
                return self.fail_with_fault(
                    f"{'lost' if kind == 'lost' else 'unsure'} at {here}: {why} after {self.sweeps} sweeps"
                    + (f" and {self.trips} trips for a fix" if kind == "goal" and self.trips else "")
                )
            if kind == "lost":
                self.unfit = self.get(bb.LOST_S) >= LOST_S
                if self.unfit:
                    self.put(bb.SPREAD_CELLS, self.spread_radius())
                    self.finding = True
            if kind == "fix":
                self.trip_swept = True
            self.note(why)
            self.sweeps += 1
            self.kind = kind
            self.turned = 0.0
            self.last_theta = None
            self.turner = self.turner_to(0.0)
            self.command("stop")
            self.feedback_message = f"relocalising at {here}: {why}"
            return Status.RUNNING
        if self.over is not None:
            self.turner, self.over = None, None
            self.command("stop")
            return Status.RUNNING
        theta = self.get(bb.POSE)[2]
        if self.last_theta is not None:
            self.turned += abs((theta - self.last_theta + 180.0) % 360.0 - 180.0)
        self.last_theta = theta
        if self.turned >= 360.0:
            if all(math.isfinite(v) for v in self.get(bb.FIX_CM)):
                # A full turn of readings, none of which the map contradicted: the belief stands confirmed,
                # even where no wall is met squarely along an axis (an aisle seen from a cross-aisle).
                self.put(bb.FIX_CM, (0.0, 0.0))
            self.over = f"swept a full turn at {self.get(bb.CELL)}: ± {self.get(bb.POSE_SD_CM):.0f} cm"
        else:
            if self.kind == "fix":
                self.follow_trip()  # the fix it came for: back at once
            if self.kind == "fix" and self.trip is None or self.kind in ("goal", "across") and self.needed() is None:
                self.over = f"found itself again after {self.turned:.0f}° at {self.get(bb.CELL)}"  # swept enough
        self.turner.target_deg = (theta + 90.0) % 360.0  # always a quarter turn ahead: round it goes
        step = self.turn(self.turner)
        if step.state == TurnState.STALLED:
            return self.fail_with_fault(f"turn stalled at {self.get(bb.CELL)} while relocalising")
        if step.state == TurnState.LOST:
            return self.fail_with_fault(f"compass unreadable for {step.unreadable_s:.1f} s at {self.get(bb.CELL)}")
        self.feedback_message = self.over or f"sweeping at {self.get(bb.CELL)}: {self.turned:.0f}° of 360°"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            self.put(bb.MOTION, STOP)
        self.turner, self.over = None, None
