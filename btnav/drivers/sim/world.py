"""The simulated world (the default driver set): a continuous differential-drive robot on the grid.

Time only moves when the runner calls ``SimClock.wait_until``: the world then moves the robot in closed
form (:mod:`.kinematics`: arcs whose length is quadratic in time), split only at events — cell
boundaries, the ends of speed ramps, obstacle steps, fault edges, kidnaps, and the compass's and the
ultrasonic's own samples when they have a rate — so one 50 ms tick costs a few microseconds. Nothing
here reads the wall clock.

- **Pose.** ``x_cm = (col + 0.5) * cell_size_cm``, ``y_cm = (row + 0.5) * cell_size_cm``; the true heading
  ``theta_deg`` grows clockwise from map-forward (0 forward, 90 right, 180 backward, 270 left).
  :meth:`SimWorld.pose_rc` gives it in cell units, cell (r, c) centred at (r, c).
- **Motion**: :mod:`.kinematics` (dead band, acceleration, wheel gain mismatch, slip, spread, creep).
- **Collisions.** The robot's centre may not enter a blocked cell (ground truth, a moving obstacle there at
  that moment, or off the map): it stops dead on the boundary, inside its own cell, the motors are cut,
  ``collisions`` grows by one and ``collided`` stays True.
- **Sensors**: :mod:`.compass`, :mod:`.ultrasonic`, :mod:`.encoders`; **moving obstacles**:
  :mod:`.obstacles`; **faults**: :mod:`.faults`. A **kidnap** carries the true robot to the centre of
  its cell at the first moment from its time on when the robot stands still (and the cell is clear).
- **Random numbers.** One ``numpy`` Generator seeded with ``seed`` feeds the compass and the ultrasonic
  (the wheel-gain side is drawn first, then normals and uniforms in blocks, in call order: a compass
  sample takes one normal, a ping one uniform and one normal); the floor's field, the drive's per-drive
  draws and the encoders' miscounts have streams of their own. So the same seed and the same calls give
  bit-identical readings, and a model that is off draws nothing.
"""

from __future__ import annotations

import math

import numpy as np

from btnav.angles import theta_of
from btnav.drivers.sim.compass import CompassModel
from btnav.drivers.sim.encoders import EncoderModel
from btnav.drivers.sim.faults import INF, FaultWindows, Kidnaps, PulseGate, check_faults
from btnav.drivers.sim.field import MagneticField
from btnav.drivers.sim.kinematics import BLEND_S, DEG, Drive
from btnav.drivers.sim.noise import Noise, substream
from btnav.drivers.sim.obstacles import Crowd, touches_body
from btnav.drivers.sim.ultrasonic import Ultrasonic
from btnav.formats.mission import Mission
from btnav.formats.scenario import Scenario, SimRobotConfig
from btnav.motion import STOP, Motion
from btnav.planning.grid import CLOCKWISE, Cell, Grid

__all__ = ["TRACK_WIDTH_CM", "SimWorld"]

#: Distance between the two wheels, for the encoder counts and the rotation of a turn in place.
TRACK_WIDTH_CM = 15.0

_EPS_CM = 1e-6
_FIELD_STREAM, _DRIVE_STREAM, _ENCODER_STREAM = 1, 2, 3


class SimWorld:
    """The ground truth of a simulated run: robot pose, motion, moving obstacles, sensors and faults."""

    def __init__(
        self,
        mission: Mission,
        scenario: Scenario | None = None,
        seed: int = 0,
        start_cell: Cell | None = None,
        start_facing: str | None = None,
        *,
        start_s: float = 0.0,
        track_width_cm: float = TRACK_WIDTH_CM,
        sensor_offset_cm: float = 0.0,
    ) -> None:
        """``start_cell`` / ``start_facing`` / ``start_s`` replace the mission's start and time 0 (a resume
        goes on from its checkpoint: obstacles, faults and kidnaps keep their own times)."""
        self.mission = mission
        self.scenario = scenario if scenario is not None else Scenario()
        robot: SimRobotConfig = self.scenario.robot
        self.robot = robot
        truth = self.scenario.world if self.scenario.world is not None else mission.grid
        if truth.shape != mission.grid.shape:
            raise ValueError(
                f"the scenario world is {truth.rows} x {truth.cols} cells but the map of mission "
                f"{mission.name!r} is {mission.grid.rows} x {mission.grid.cols}; they must have the same shape"
            )
        self.truth: Grid = truth
        cell = mission.start_cell if start_cell is None else (int(start_cell[0]), int(start_cell[1]))
        facing = mission.start_facing if start_facing is None else start_facing
        if facing not in CLOCKWISE:
            raise ValueError(f"start facing {facing!r} is not one of {', '.join(CLOCKWISE)}")
        if not truth.in_bounds(cell):
            raise ValueError(f"start cell {cell} is outside the {truth.rows} x {truth.cols} map")
        if truth.blocked[cell]:
            raise ValueError(f"start cell {cell} is blocked in the simulated world")
        if not (math.isfinite(start_s) and start_s >= 0):
            raise ValueError(f"start time {start_s} s must be a number >= 0")
        if track_width_cm <= 0:
            raise ValueError(f"track width {track_width_cm} cm must be positive")
        for k in self.scenario.kidnaps:
            if not truth.in_bounds(k.cell) or truth.blocked[k.cell]:
                raise ValueError(f"kidnap at {k.at_s:g} s: cell {tuple(k.cell)} is off the map or a wall")

        self._cs = float(mission.cell_size_cm)
        self._inv_cs = 1.0 / self._cs
        self._chunk_cm = 0.25 * self._cs
        self._t = float(start_s)
        self._row, self._col = cell
        self._x = (cell[1] + 0.5) * self._cs
        self._y = (cell[0] + 0.5) * self._cs
        self._theta = theta_of(facing)
        self._motion: Motion = STOP
        self.collisions = 0
        self.collided = False
        self.kidnapped = 0

        rng = np.random.default_rng(seed)
        side = 1.0 if rng.random() < 0.5 else -1.0  # the side of the wheel mismatch, drawn first
        noise = Noise(rng)
        faults = check_faults(self.scenario.faults)
        self._crowd = Crowd(truth, self.scenario.obstacles)
        self._drive = Drive(robot, track_width_cm, side, substream(seed, _DRIVE_STREAM))
        self._drive.t = self._t
        field = None
        if robot.compass_field_sd_deg > 0:
            field = MagneticField(
                robot.compass_field_sd_deg, robot.compass_field_cells * self._cs, substream(seed, _FIELD_STREAM)
            )
        self._compass = CompassModel(
            mission, robot, noise, field, FaultWindows("compass", faults["compass"]), start_s=self._t
        )
        #: The hard-iron offsets and soft-iron scales the heading is corrected with (drivers.compass).
        self.compass_offsets, self.compass_scales = self._compass.offsets, self._compass.scales
        self._ultra = Ultrasonic(
            mission, robot, self._crowd, noise, FaultWindows("range", faults["range"]), sensor_offset_cm, self._t
        )
        self._encoders = EncoderModel(
            mission, robot, FaultWindows("encoders", faults["encoders"]), substream(seed, _ENCODER_STREAM)
        )
        self._pulses = PulseGate(faults["encoders"])
        self._encoders.counting = self._pulses.counting(self._t)
        self._kidnaps = Kidnaps(self.scenario.kidnaps, self._t)
        self._next_event = INF
        self._process_events()

    # -- telemetry -------------------------------------------------------------------------------

    def now_s(self) -> float:
        """Simulated time in seconds."""
        return self._t

    def pose(self) -> tuple[float, float, float]:
        """True ``(x_cm, y_cm, theta_deg)`` of the robot's centre."""
        return (self._x, self._y, self._theta)

    def pose_rc(self) -> tuple[float, float, float]:
        """True ``(row, col, theta_deg)`` in cell units, cell (r, c) centred at (r, c): what traces record."""
        return (self._y * self._inv_cs - 0.5, self._x * self._inv_cs - 0.5, self._theta)

    def cell(self) -> Cell:
        """The cell ``(row, col)`` the robot's centre is in."""
        return (self._row, self._col)

    @property
    def motion(self) -> Motion:
        """The motor command being executed (STOP after a collision)."""
        return self._motion

    def obstacle_cells(self) -> set[Cell]:
        """Cells occupied by moving obstacles right now."""
        return self._crowd.cells()

    def is_blocked(self, cell: Cell) -> bool:
        """True when ``cell`` is off the map, blocked in the ground truth or holds a moving obstacle now."""
        return self._crowd.is_blocked(cell)

    # -- motion ----------------------------------------------------------------------------------

    def set_motion(self, motion: Motion) -> None:
        """Execute ``motion`` from now until the next command."""
        if motion == self._motion:
            return
        self._motion = motion
        self._drive.command(motion, self._t, self._theta)
        if self._kidnaps.due(self._t) is not None:
            self._kidnap()
        self._schedule()

    def advance_to(self, t_s: float) -> None:
        """Move the world on to time ``t_s``; a time in the past is a no-op."""
        if not math.isfinite(t_s):
            raise ValueError(f"cannot advance the simulated clock to {t_s}")
        drive = self._drive
        while self._t < t_s:
            nxt = self._next_event
            t_stop = t_s if t_s < nxt else nxt
            if t_stop > self._t:
                if drive.moving:
                    self._move(t_stop)
                else:
                    self._t = t_stop
            if self._t >= self._next_event:
                self._process_events()
        if self._crowd.n_waiting:  # the robot moved: a walker waiting at its side may go on
            self._retry_waiting()

    def _move(self, t_end: float) -> None:
        """Move until ``t_end``, or less when the robot hits something or enters a cell a walker waits for."""
        drive = self._drive
        t0 = self._t
        if not drive.proportional and t_end - t0 > BLEND_S:
            t_end = t0 + BLEND_S
        dt = t_end - t0
        dl, dr = drive.travel(dt)
        s, phi, cx, cy = drive.body(dl, dr)
        length = abs(s) + abs(cx) + abs(cy)
        n = 1 if length <= self._chunk_cm else math.ceil(length / self._chunk_cm)
        ds, dphi, dcx, dcy = s / n, phi / n, cx / n, cy / n
        dth = dphi / DEG
        pl, pr = dl / n, dr / n
        translates = length > 0.0
        inv = self._inv_cs
        enc = self._encoders
        hit = False
        for i in range(n):
            x0, y0, th0 = self._x, self._y, self._theta
            u = 1.0
            if translates:
                a0 = th0 * DEG
                if dphi == 0.0:
                    x1 = x0 + ds * math.sin(a0)
                    y1 = y0 - ds * math.cos(a0)
                else:
                    half = 0.5 * dphi
                    chord = ds * math.sin(half) / half
                    x1 = x0 + chord * math.sin(a0 + half)
                    y1 = y0 - chord * math.cos(a0 + half)
                x1 += dcx
                y1 += dcy
                r1 = math.floor(y1 * inv)
                c1 = math.floor(x1 * inv)
                if r1 != self._row or c1 != self._col:
                    u, hit = self._cross(x0, y0, x1, y1, r1, c1)
                if u >= 1.0:
                    self._x, self._y = x1, y1
            th = (th0 + dth * u) % 360.0
            self._theta = th if th < 360.0 else 0.0
            if enc.counting:
                enc.wl += pl * u
                enc.wr += pr * u
            if u < 1.0:
                self._t = t0 + drive.time_of(dt, (i + u) / n)
                if hit:
                    self._motion = STOP
                    drive.halt(self._t)
                    self._schedule()
                else:
                    drive.sync(self._t)
                    self._retry_waiting()
                return
        self._t = t_end
        drive.sync(t_end)

    def _cross(self, x0: float, y0: float, x1: float, y1: float, r1: int, c1: int) -> tuple[float, bool]:
        """Follow the chord into cell (r1, c1); returns the fraction of it driven and whether it hit.

        The fraction is less than 1 when the robot stopped on a boundary (a collision, counted here) or
        entered a cell while an obstacle waits for it to leave (the obstacle moves at that instant; the
        motion goes on from there).
        """
        cs = self._cs
        dx, dy = x1 - x0, y1 - y0
        r, c = self._row, self._col
        sr = 1 if r1 > r else -1
        sc = 1 if c1 > c else -1
        while r != r1 or c != c1:
            ux = ((c + (sc > 0)) * cs - x0) / dx if c != c1 else INF
            uy = ((r + (sr > 0)) * cs - y0) / dy if r != r1 else INF
            if ux <= uy:
                nr, nc, u = r, c + sc, ux
            else:
                nr, nc, u = r + sr, c, uy
            u = min(max(u, 0.0), 1.0)
            if self._crowd.is_blocked((nr, nc)):
                self._place(x0 + u * dx, y0 + u * dy, r, c)
                self.collisions += 1
                self.collided = True
                return min(u, 1.0 - 1e-12), True
            r, c = nr, nc
            self._row, self._col = r, c
            if self._crowd.n_waiting:
                u = min(u, 1.0 - 1e-12)
                self._place(x0 + u * dx, y0 + u * dy, r, c)
                return u, False
        return 1.0, False

    def _place(self, x: float, y: float, r: int, c: int) -> None:
        """Put the robot's centre at (x, y), nudged to lie inside cell (r, c)."""
        cs = self._cs
        self._x = min(max(x, c * cs + _EPS_CM), (c + 1) * cs - _EPS_CM)
        self._y = min(max(y, r * cs + _EPS_CM), (r + 1) * cs - _EPS_CM)

    def _kidnap(self) -> None:
        """Carry the robot to the due kidnap's cell when it stands still and the cell is clear."""
        cell = self._kidnaps.due(self._t)
        if cell is None or self._drive.moving or self._crowd.is_blocked(cell):
            return
        self._kidnaps.done()
        self._row, self._col = cell
        self._x = (cell[1] + 0.5) * self._cs
        self._y = (cell[0] + 0.5) * self._cs
        self.kidnapped += 1
        self._retry_waiting()

    # -- events ----------------------------------------------------------------------------------

    def _process_events(self) -> None:
        """Fire every event due by now, then find the next one."""
        t = self._t
        if self._crowd.next_t <= t:
            self._crowd.fire_due(t, (self._row, self._col), self._touches_robot)
        if self._pulses.next_t <= t:
            self._encoders.counting = self._pulses.counting(t)
        if self._drive.next_t <= t:
            self._drive.phase_end(t)
        if self._kidnaps.due(t) is not None:
            self._kidnap()
        if self._compass.next_t <= t:
            self._compass.sample(self._x, self._y, self._theta, self._drive.pwm)
        if self._ultra.next_t <= t:
            self._ultra.scheduled_ping(self._x, self._y, self._theta)
        self._schedule()

    def _schedule(self) -> None:
        """The time of the next event (a due kidnap that must wait is retried at every event and command)."""
        kidnap = self._kidnaps.next_t
        self._next_event = min(
            self._crowd.next_t,
            self._pulses.next_t,
            self._drive.next_t,
            kidnap if kidnap > self._t else INF,
            self._compass.next_t,
            self._ultra.next_t,
        )

    def _retry_waiting(self) -> None:
        """The robot changed cell: obstacles waiting for it move now."""
        self._crowd.retry_waiting(self._t, (self._row, self._col), self._touches_robot)
        self._schedule()

    def _touches_robot(self, cell: Cell) -> bool:
        return touches_body(self._x, self._y, cell, self._cs)

    # -- sensors ---------------------------------------------------------------------------------

    def true_heading_bearing(self) -> float:
        """The compass bearing of the true heading, before bias, field, motor offset and noise."""
        return self._compass.true_bearing(self._theta)

    def read_compass(self) -> float | None:
        """One compass reading (what :class:`SimCompass` returns)."""
        return self._compass.read(self._t, self._x, self._y, self._theta, self._drive.pwm)

    def read_raw(self) -> tuple[int, int, int] | None:
        """One raw magnetometer reading (what :meth:`SimCompass.read_raw` returns)."""
        return self._compass.read_raw(self._t, self._x, self._y, self._theta, self._drive.pwm)

    def turn_by_hand(self, theta_deg: float) -> None:
        """Set the true heading (0 map-forward, 90 right, ...), as a person turning the robot by hand
        would: no wheel ticks, position and motor command unchanged."""
        if not math.isfinite(theta_deg):
            raise ValueError(f"cannot turn the simulated robot to {theta_deg} degrees")
        th = float(theta_deg) % 360.0
        self._theta = th if th < 360.0 else 0.0

    def read_range_cm(self) -> float | None:
        """One ultrasonic reading (what :class:`SimRangefinder` returns)."""
        return self._ultra.read(self._t, self._x, self._y, self._theta)

    def read_ticks(self) -> tuple[int, int]:
        """Cumulative (left, right) encoder counts (what :class:`SimEncoders` returns)."""
        return self._encoders.read(self._t)
