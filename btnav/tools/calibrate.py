"""The robot owner's set-up steps: measure the four map bearings, calibrate the compass and the wheels,
and write the results back into the mission file without disturbing anything else in it.

Every step drives the robot through a :class:`~btnav.drivers.base.DriverSet` and takes its time from
``drivers.clock`` (the simulator's clock jumps; the Pi's sleeps), so the same code runs on the simulator
in tests and on the robot. Anything that moves the motors stops them on every way out (``finally``).

- :func:`measure_bearings`: the paper's set-up step. Face the robot along each map direction in turn
  (clockwise: forward, right, backward, left) and average the compass there.
- :func:`calibrate_compass`: a slow spin in place collecting the raw magnetometer field; hard-iron
  offsets = (max + min) / 2 per axis, soft-iron scales from the ratio of the half-ranges (HARDWARE.md).
- :func:`calibrate_drive`: a timed straight run; encoder ticks over the distance driven give ticks per
  cell (and the wheel circumference that makes the mission say so), the compass gives the drift.
- :func:`measure_dead_band`: a PWM ramp from 0 in small steps (a turn in place, or a forward drive)
  until both wheels count; the smallest PWM that moves them, plus a margin, is ``behaviour.min_turn_pwm``.

The results go back into the mission file with :func:`btnav.mission_edit.write_mission_values`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, TextIO

from btnav.angles import bearing_gaps, signed_diff_deg, theta_of, wrap_deg
from btnav.errors import CalibrationError, DriverError
from btnav.formats.mission import Mission
from btnav.motion import Action, Motion
from btnav.planning.grid import CLOCKWISE
from btnav.runner.safety import MotionGuard

if TYPE_CHECKING:
    from btnav.drivers.base import DriverSet

__all__ = [
    "DEAD_BAND_MARGIN",
    "DEAD_BAND_STEP",
    "DEAD_BAND_WINDOW_S",
    "DEFAULT_SPIN_PWM",
    "CompassCalibration",
    "DeadBand",
    "DriveCalibration",
    "calibrate_compass",
    "calibrate_drive",
    "circular_mean_deg",
    "hand_turner",
    "measure_bearings",
    "measure_dead_band",
    "report_bearings",
]

#: Spin PWM when none is given: the paper's turn PWM (30 %); the CLI passes ``behaviour.turn_pwm``.
DEFAULT_SPIN_PWM = 0.3
#: The spin goes on past one full turn by this much, so both ends of every axis were surely seen.
TURN_MARGIN_DEG = 10.0
#: Fewest raw field samples a compass calibration accepts.
MIN_FIELD_SAMPLES = 20
#: Readings facing one direction that spread more than this (circular standard deviation) are refused.
MAX_SPREAD_DEG = 10.0
#: Compass readings averaged before and after the drive run, for the drift.
DRIFT_SAMPLES = 10
#: The dead-band ramp: PWM steps of DEAD_BAND_STEP from 0, each held up to DEAD_BAND_WINDOW_S (less once
#: both wheels have counted). The result is at most one step above the PWM where the wheels start to move.
DEAD_BAND_STEP = 0.05
DEAD_BAND_WINDOW_S = 1.0
#: Added to the measured dead band for ``behaviour.min_turn_pwm``: the band grows as the battery sags, on
#: carpet and with a load, and a turn stuck in it wastes its stall time (0.5 s) before it raises its PWM.
DEAD_BAND_MARGIN = 0.05

_WHERE = {
    "forward": "map-forward: toward row 0, the top of the map",
    "right": "map-right: toward the last column",
    "backward": "map-backward: toward the last row, the bottom of the map",
    "left": "map-left: toward column 0",
}


def circular_mean_deg(angles_deg: Sequence[float]) -> tuple[float, float]:
    """The circular mean in [0, 360) of ``angles_deg`` and their circular standard deviation in degrees
    (350 and 10 average to 0, not 180)."""
    if not angles_deg:
        raise ValueError("the circular mean of no angles is undefined")
    s = sum(math.sin(math.radians(a)) for a in angles_deg) / len(angles_deg)
    c = sum(math.cos(math.radians(a)) for a in angles_deg) / len(angles_deg)
    r = min(1.0, math.hypot(s, c))
    spread = math.degrees(math.sqrt(-2.0 * math.log(r))) if r > 0.0 else math.inf
    return wrap_deg(math.degrees(math.atan2(s, c))), spread


def _read_headings(drivers: DriverSet, samples: int, hz: float) -> tuple[list[float], str | None]:
    """``samples`` compass readings paced at ``hz`` on the drivers' clock; unreadable ones (None or a
    DriverError) are skipped. Returns the readable ones and the last error message."""
    clock = drivers.clock
    t0 = clock.now_s()
    readings: list[float] = []
    last_error: str | None = None
    for k in range(1, samples + 1):
        clock.wait_until(t0 + k / hz)
        try:
            value = drivers.compass.heading_deg()
        except OSError as exc:  # DriverError is an OSError; a bare OSError from a plugin is a fault too
            last_error = str(exc)
            continue
        if value is None:
            last_error = "the compass returned no reading"
            continue
        readings.append(float(value))
    return readings, last_error


def _check_rate(hz: float, samples: int | None = None) -> None:
    if not (hz > 0 and math.isfinite(hz)):
        raise ValueError(f"sample rate {hz} Hz must be a positive number")
    if samples is not None and samples < 1:
        raise ValueError(f"samples {samples} must be at least 1")


# --- bearings ---------------------------------------------------------------------------------------


def measure_bearings(
    drivers: DriverSet, ask: Callable[[str], object], samples: int = 20, hz: float = 20.0
) -> dict[str, float]:
    """The compass bearing of each map direction, measured on site (the paper's set-up step).

    For forward, right, backward and left in that (clockwise) order, ``ask(message)`` is called to
    have the robot faced that way — the CLI prints the message and waits for Enter; on the simulator
    :func:`hand_turner` turns the robot — then ``samples`` readings at ``hz`` are averaged (circular
    mean; None and DriverError readings skipped). Returns ``{direction: bearing}`` in [0, 360) rounded
    to 0.1°, in clockwise order as the mission loader requires.

    Raises :class:`~btnav.errors.DriverError` when fewer than half the readings of a direction are
    readable, :class:`CalibrationError` when they spread more than ``MAX_SPREAD_DEG`` (the robot moved,
    or a magnet is near) or when the four bearings do not go round clockwise.
    """
    _check_rate(hz, samples)
    bearings: dict[str, float] = {}
    for direction in CLOCKWISE:
        ask(f"face the robot {_WHERE[direction]}")
        readings, last_error = _read_headings(drivers, samples, hz)
        if 2 * len(readings) < samples:
            raise DriverError(
                f"compass facing {direction}: only {len(readings)} of {samples} readings were readable "
                f"(last problem: {last_error}); check the compass with btnav sensors"
            )
        mean, spread = circular_mean_deg(readings)
        if spread > MAX_SPREAD_DEG:
            raise CalibrationError(
                f"compass facing {direction}: the readings spread {spread:.1f}° (more than {MAX_SPREAD_DEG:g}°); "
                f"hold the robot still and keep magnets and motors' wires away, then measure again"
            )
        bearings[direction] = wrap_deg(round(mean, 1))
    values = [bearings[d] for d in CLOCKWISE]
    if bearing_gaps(values) is None:
        shown = ", ".join(f"{d} {v:g}" for d, v in bearings.items())
        raise CalibrationError(
            f"the measured bearings do not grow clockwise from forward to right to backward to left ({shown}): "
            f"turn the robot to its right from one direction to the next, and check the compass is mounted "
            f"face up"
        )
    return bearings


def hand_turner(drivers: DriverSet) -> Callable[[str], None]:
    """An ``ask`` for :func:`measure_bearings` on the simulator: each call turns the simulated robot by
    hand to the next map direction in clockwise order (forward, right, backward, left)."""
    world = drivers.world
    if world is None or not hasattr(world, "turn_by_hand"):
        raise CalibrationError("only the simulator can turn the robot by itself; on a robot, turn it by hand")
    directions: Iterator[str] = itertools.cycle(CLOCKWISE)

    def ask(message: str) -> None:
        world.turn_by_hand(theta_of(next(directions)))

    return ask


# --- compass ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CompassCalibration:
    """The result of a calibration spin: what to write to ``drivers.compass`` and how good it is.

    ``offsets`` are the hard-iron offsets (x, y) in LSB; ``scales`` the soft-iron scales, normalised so
    that both axes reach the mean half-range (their mean is not 1; only their ratio matters for the
    heading). ``residual_deg`` is the RMS deviation of the corrected field from a circle, as heading
    error (a radius off by 1 % is about 0.57°). ``before_deg`` is the largest heading change the new
    calibration makes against the compass's current one: the error the robot had before.
    """

    offsets: tuple[float, float]
    scales: tuple[float, float]
    residual_deg: float
    samples: int
    before_deg: float
    turned_deg: float
    duration_s: float

    def mission_values(self) -> dict[str, list[float]]:
        """The ``drivers.compass`` keys for :func:`write_mission_values`."""
        return {"offsets": list(self.offsets), "scales": list(self.scales)}

    def report(self) -> list[str]:
        """What ``btnav calibrate compass`` prints."""
        return [
            f"offsets [{self.offsets[0]:g}, {self.offsets[1]:g}]  scales [{self.scales[0]:g}, {self.scales[1]:g}]  "
            f"({self.samples} samples in {self.duration_s:.1f} s, {self.turned_deg:.0f}° turned)",
            f"heading error before: up to {self.before_deg:.1f}°; after: {self.residual_deg:.2f}° RMS",
        ]


def calibrate_compass(
    drivers: DriverSet,
    duration_s: float = 20.0,
    pwm: float | None = None,
    hz: float = 20.0,
    *,
    max_s: float | None = None,
    watchdog_s: float | None = None,
    progress: TextIO | None = None,
) -> CompassCalibration:
    """Spin right in place at a low PWM collecting ``compass.read_raw()``, then fit hard- and soft-iron
    corrections. The spin lasts ``duration_s`` or until the heading has turned through a full turn (plus
    ``TURN_MARGIN_DEG``), whichever is later; the turn is counted from the compass itself, nothing else.

    ``pwm`` None: :data:`DEFAULT_SPIN_PWM`. ``max_s`` (default 3 x ``duration_s``, at least
    ``duration_s`` + 30 s) ends a spin that never completes a turn with a :class:`CalibrationError`.
    The spin runs in a :class:`~btnav.runner.safety.MotionGuard` (signals, ``watchdog_s``, the motors
    stopped on every way out). ``progress`` gets a line redrawn once a second. Needs a compass with
    ``read_raw()``.
    """
    read_raw = getattr(drivers.compass, "read_raw", None)
    if not callable(read_raw):
        raise CalibrationError(
            f"the compass driver {type(drivers.compass).__name__} has no read_raw(): compass calibration needs "
            f"the raw magnetometer field (HMC5883L, QMC5883L or the simulator)"
        )
    _check_rate(hz)
    if not (duration_s > 0 and math.isfinite(duration_s)):
        raise ValueError(f"spin duration {duration_s} s must be a positive number")
    pwm = DEFAULT_SPIN_PWM if pwm is None else float(pwm)
    if not 0.0 < pwm <= 1.0:
        raise ValueError(f"spin PWM {pwm} must be in (0, 1]")
    limit_s = max_s if max_s is not None else max(3.0 * duration_s, duration_s + 30.0)

    clock = drivers.clock
    xs: list[float] = []
    ys: list[float] = []
    raw_error: str | None = None
    turned = 0.0
    last_heading: float | None = None
    t0 = clock.now_s()
    elapsed = 0.0
    shown = -1
    with MotionGuard(drivers.motors, watchdog_s=watchdog_s) as guard:
        drivers.motors.apply(Motion("right", pwm))
        k = 0
        while True:
            k += 1
            clock.wait_until(t0 + k / hz)
            guard.feed()
            try:
                raw = read_raw()
            except OSError as exc:
                raw, raw_error = None, str(exc)
            if raw is not None:
                xs.append(float(raw[0]))
                ys.append(float(raw[1]))
            try:
                heading = drivers.compass.heading_deg()
            except OSError:
                heading = None
            if heading is not None:
                if last_heading is not None:
                    turned += signed_diff_deg(heading, last_heading)
                last_heading = heading
            elapsed = clock.now_s() - t0
            if progress is not None and int(elapsed) != shown:
                shown = int(elapsed)
                progress.write(f"\r  spinning: {elapsed:4.0f} s, {abs(turned):4.0f}° turned, {len(xs)} samples  ")
                progress.flush()
            if elapsed >= duration_s and abs(turned) >= 360.0 + TURN_MARGIN_DEG:
                break
            if elapsed >= limit_s:
                raise CalibrationError(
                    f"the compass turned only {abs(turned):.0f}° of the 360° needed in {elapsed:.0f} s of spinning "
                    f"right at PWM {pwm:g}: check that the robot turns (a higher --pwm?) and that the compass reads "
                    f"(btnav sensors)"
                )
    if progress is not None:
        progress.write("\n")

    if len(xs) < MIN_FIELD_SAMPLES:
        raise DriverError(
            f"compass: only {len(xs)} raw field readings in {elapsed:.0f} s (at least {MIN_FIELD_SAMPLES} needed); "
            f"last problem: {raw_error}"
        )
    half_x = (max(xs) - min(xs)) / 2.0
    half_y = (max(ys) - min(ys)) / 2.0
    if min(half_x, half_y) <= 0.0:
        raise CalibrationError(
            "the raw field did not change on one axis during the spin: the compass is not reading the field "
            "(check it is mounted flat, away from the motors)"
        )
    offsets = ((max(xs) + min(xs)) / 2.0, (max(ys) + min(ys)) / 2.0)
    mean_half = (half_x + half_y) / 2.0
    scales = (mean_half / half_x, mean_half / half_y)
    offsets = (round(offsets[0], 1), round(offsets[1], 1))
    scales = (round(scales[0], 4), round(scales[1], 4))

    radii = [math.hypot((x - offsets[0]) * scales[0], (y - offsets[1]) * scales[1]) for x, y in zip(xs, ys)]
    radius = sum(radii) / len(radii)
    residual = math.degrees(math.sqrt(sum(((r - radius) / radius) ** 2 for r in radii) / len(radii)))

    old_offsets = tuple(getattr(drivers.compass, "offsets", (0.0, 0.0)))
    old_scales = tuple(getattr(drivers.compass, "scales", (1.0, 1.0)))
    before = 0.0
    for x, y in zip(xs, ys):
        new = math.atan2((y - offsets[1]) * scales[1], (x - offsets[0]) * scales[0])
        old = math.atan2((y - old_offsets[1]) * old_scales[1], (x - old_offsets[0]) * old_scales[0])
        before = max(before, abs(signed_diff_deg(math.degrees(new), math.degrees(old))))
    return CompassCalibration(
        offsets=offsets,
        scales=scales,
        residual_deg=residual,
        samples=len(xs),
        before_deg=before,
        turned_deg=abs(turned),
        duration_s=elapsed,
    )


# --- drive ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DriveCalibration:
    """The result of a straight calibration run.

    ``ticks_per_cell`` is what the wheels counted per cell of distance driven (the mean of the two
    wheels); ``configured_ticks_per_cell`` what the mission's robot section says now, and
    ``wheel_circumference_cm`` the circumference that would make it say ``ticks_per_cell`` (write it
    to ``robot.wheel_circumference_cm``). ``drift_deg`` is the heading change over the run, signed
    (positive: veered right), None when the compass could not be read. ``stop_reason`` is ``time`` or
    why the run ended early.
    """

    ticks_left: int
    ticks_right: int
    distance_cm: float
    ticks_per_cell: float
    drift_deg: float | None
    configured_ticks_per_cell: float
    wheel_circumference_cm: float
    driven_s: float
    distance_source: str
    stop_reason: str = "time"

    def report(self) -> list[str]:
        """What ``btnav calibrate drive`` prints."""
        where = {"measured": "measured", "simulator": "the simulator's truth", "asked": "measured"}[
            self.distance_source
        ]
        change = (self.ticks_per_cell / self.configured_ticks_per_cell - 1.0) * 100.0
        lines = [
            f"drove {self.distance_cm:g} cm ({where}) in {self.driven_s:.1f} s: "
            f"{self.ticks_left} ticks left, {self.ticks_right} right",
            f"ticks per cell {self.ticks_per_cell:.1f} (the mission says {self.configured_ticks_per_cell:.1f}, "
            f"{change:+.1f} %); robot.wheel_circumference_cm {self.wheel_circumference_cm:g} would match",
        ]
        if self.drift_deg is None:
            lines.append("drift: unknown (the compass could not be read)")
        else:
            side = "right" if self.drift_deg > 0 else "left" if self.drift_deg < 0 else "straight"
            lines.append(f"drift {self.drift_deg:+.1f}° over the run (veers {side})")
        if self.stop_reason != "time":
            lines.append(f"stopped early: {self.stop_reason}")
        return lines


def report_bearings(measured: Mapping[str, float], current: Mapping[str, float] | None = None) -> list[str]:
    """What ``btnav calibrate bearings`` prints: one line per direction, with the change from ``current``
    (the mission's bearings) when given."""
    lines = []
    for direction, value in measured.items():
        line = f"{direction:<8} {value:5.1f}°"
        if current is not None and direction in current:
            line += f"  (mission {current[direction]:g}°, {signed_diff_deg(value, current[direction]):+.1f}°)"
        lines.append(line)
    return lines


def _mean_heading(drivers: DriverSet, hz: float) -> float | None:
    readings, _ = _read_headings(drivers, DRIFT_SAMPLES, hz)
    return circular_mean_deg(readings)[0] if readings else None


def calibrate_drive(
    drivers: DriverSet,
    mission: Mission,
    seconds: float = 3.0,
    measured_cm: float | None = None,
    hz: float = 20.0,
    *,
    measure: Callable[[str], float] | None = None,
    settle_s: float = 0.5,
    watchdog_s: float | None = None,
) -> DriveCalibration:
    """Drive forward at ``behaviour.forward_pwm`` for ``seconds`` (stopping early when the ultrasonic
    sees something closer than ``behaviour.stop_margin_cm``), let the robot settle, and compare the
    encoder ticks with the distance driven.

    The distance is ``measured_cm`` when given (what the owner measured with a tape); otherwise, on the
    simulator, the true displacement from ``drivers.world`` — the one place a calibration uses the
    simulator's ground truth, standing in for the tape; otherwise ``measure(prompt)`` is called after
    the run (the CLI asks the owner). The drive runs in a :class:`~btnav.runner.safety.MotionGuard`
    (signals, ``watchdog_s``, the motors stopped on every way out). When ``measure`` gives no answer the
    CalibrationError names the ticks counted, so the run is not lost.
    """
    _check_rate(hz)
    if not (seconds > 0 and math.isfinite(seconds)):
        raise ValueError(f"drive time {seconds} s must be a positive number")
    if measured_cm is not None and not (measured_cm > 0 and math.isfinite(measured_cm)):
        raise ValueError(f"measured distance {measured_cm} cm must be a positive number")
    world = drivers.world if measured_cm is None and callable(getattr(drivers.world, "pose", None)) else None
    if measured_cm is None and world is None and measure is None:
        raise CalibrationError(
            "drive calibration on a robot needs the distance driven: measure it with a tape and pass it "
            "(measured_cm / --distance-cm), or let it ask"
        )
    clock = drivers.clock
    pwm = mission.behaviour.forward_pwm
    stop_cm = mission.behaviour.stop_margin_cm

    heading_before = _mean_heading(drivers, hz)
    ticks_before = drivers.encoders.ticks()
    pose_before = world.pose() if world is not None else None
    collisions_before = getattr(drivers.world, "collisions", None)
    stop_reason = "time"
    t0 = clock.now_s()
    with MotionGuard(drivers.motors, watchdog_s=watchdog_s) as guard:
        drivers.motors.apply(Motion("forward", pwm))
        k = 0
        while clock.now_s() - t0 < seconds:
            k += 1
            clock.wait_until(min(t0 + k / hz, t0 + seconds))
            guard.feed()
            try:
                ahead = drivers.rangefinder.range_cm()
            except OSError:
                ahead = None
            if ahead is not None and ahead < stop_cm:
                stop_reason = f"obstacle {ahead:.0f} cm ahead after {clock.now_s() - t0:.1f} s"
                break
    driven_s = clock.now_s() - t0
    clock.wait_until(clock.now_s() + settle_s)
    ticks_after = drivers.encoders.ticks()
    heading_after = _mean_heading(drivers, hz)

    if collisions_before is not None and drivers.world.collisions > collisions_before:
        raise CalibrationError(
            f"the robot hit something during the run (after {driven_s:.1f} s; the simulator saw it): the ticks "
            f"counted against it say nothing about the distance; start it with room ahead and to the sides"
        )
    if measured_cm is not None:
        distance, source = float(measured_cm), "measured"
    elif world is not None:
        x0, y0, _ = pose_before  # type: ignore[misc]
        x1, y1, _ = world.pose()
        distance, source = math.hypot(x1 - x0, y1 - y0), "simulator"
    else:
        assert measure is not None
        left_ticks, right_ticks = int(ticks_after[0]) - int(ticks_before[0]), int(ticks_after[1]) - int(ticks_before[1])
        counted = f"{left_ticks} (left) and {right_ticks} (right)"
        try:
            asked = measure("how far did the robot drive, in cm (measure the straight line)? ")
        except CalibrationError as exc:
            raise CalibrationError(
                f"{exc}; the wheels counted {counted} ticks over {driven_s:.1f} s: run again with --distance-cm CM"
            ) from None
        distance, source = float(asked), "asked"
        if not (distance > 0 and math.isfinite(distance)):
            raise ValueError(f"measured distance {distance} cm must be a positive number")
    left = int(ticks_after[0]) - int(ticks_before[0])
    right = int(ticks_after[1]) - int(ticks_before[1])
    mean_ticks = (left + right) / 2.0
    if mean_ticks <= 0:
        raise CalibrationError(
            f"the encoders counted {left} (left) and {right} (right) ticks while driving forward for {driven_s:.1f} s: "
            f"check the encoder wiring (btnav sensors shows the counts) and that the wheels turn"
        )
    if distance <= 0.5:
        raise CalibrationError(
            f"the robot moved only {distance:.1f} cm in {driven_s:.1f} s ({stop_reason}); give it room to drive"
        )
    per_rev = mission.robot.counts_per_rev
    drift = None
    if heading_before is not None and heading_after is not None:
        drift = round(signed_diff_deg(heading_after, heading_before), 2)
    return DriveCalibration(
        ticks_left=left,
        ticks_right=right,
        distance_cm=round(distance, 2),
        ticks_per_cell=mean_ticks / distance * mission.cell_size_cm,
        drift_deg=drift,
        configured_ticks_per_cell=mission.ticks_per_cell,
        wheel_circumference_cm=round(distance / mean_ticks * per_rev, 3),
        driven_s=driven_s,
        distance_source=source,
        stop_reason=stop_reason,
    )


# --- dead band --------------------------------------------------------------------------------------

_RAMPED = {"right": "turning right in place", "left": "turning left in place", "forward": "driving forward"}


@dataclass(frozen=True)
class DeadBand:
    """The result of a dead-band ramp: ``pwm`` is the smallest PWM of the ramp at which both wheels
    counted within ``window_s`` (``ticks``: what they counted there), so the motors' dead band lies
    below it, at most one ``step`` below. ``action`` is ``right`` (a turn in place) or ``forward``."""

    action: str
    pwm: float
    ticks: tuple[int, int]
    step: float
    window_s: float
    ramp_s: float

    @property
    def min_turn_pwm(self) -> float:
        """What ``behaviour.min_turn_pwm`` should say: the measured PWM plus :data:`DEAD_BAND_MARGIN`."""
        return round(min(1.0, self.pwm + DEAD_BAND_MARGIN), 2)

    def report(self) -> list[str]:
        """What ``btnav calibrate drive`` prints about the ramp."""
        return [
            f"dead band {_RAMPED[self.action]}: the wheels first counted at PWM {self.pwm:g} "
            f"(ticks {self.ticks[0]} left, {self.ticks[1]} right; steps of {self.step:g} held up to "
            f"{self.window_s:g} s, {self.ramp_s:.1f} s in all)"
        ]


def _check_ahead(drivers: DriverSet, stop_cm: float, pwm: float) -> None:
    try:
        ahead = drivers.rangefinder.range_cm()
    except OSError:
        return
    if ahead is not None and ahead < stop_cm:
        raise CalibrationError(
            f"the dead-band ramp driving forward stopped at PWM {pwm:g}: an obstacle {ahead:.0f} cm ahead; "
            f"give the robot room"
        )


def _ramp(count: int, step: float) -> Iterator[float]:
    for k in range(1, count + 1):
        yield round(min(1.0, k * step), 6)


def measure_dead_band(
    drivers: DriverSet,
    action: Action = "right",
    *,
    stop_cm: float | None = None,
    step: float = DEAD_BAND_STEP,
    window_s: float = DEAD_BAND_WINDOW_S,
    hz: float = 20.0,
    settle_s: float = 0.5,
    watchdog_s: float | None = None,
) -> DeadBand:
    """Ramp the PWM of ``action`` (``right``/``left``: a turn in place, ``forward``) up from 0 in
    ``step`` increments, holding each until both wheels have counted at least one tick since it began or
    ``window_s`` has passed, and return the first PWM at which both counted. The wheels keep turning
    from one step to the next (no stop in between), so the ramp ends a fraction of a turn or a few cm
    from where it began. Driving forward, an ultrasonic reading closer than ``stop_cm`` ends the ramp
    with a :class:`CalibrationError`. Time from ``drivers.clock``; the ramp runs in a
    :class:`~btnav.runner.safety.MotionGuard` (signals, ``watchdog_s``, the motors stopped on every way
    out), then waits ``settle_s`` for the wheels to stop.

    Raises :class:`CalibrationError` naming the silent wheel when the wheels never both count up to PWM 1.0.
    """
    if action not in _RAMPED:
        raise ValueError(f"dead-band ramp action {action!r} is not one of {', '.join(_RAMPED)}")
    if not (0.0 < step <= 0.5):
        raise ValueError(f"dead-band ramp step {step} must be in (0, 0.5]")
    if not (window_s > 0 and math.isfinite(window_s)):
        raise ValueError(f"dead-band window {window_s} s must be a positive number")
    _check_rate(hz)
    clock = drivers.clock
    polls = max(1, math.ceil(window_s * hz))
    best = (0, 0)
    found: tuple[float, tuple[int, int]] | None = None
    t0 = clock.now_s()
    with MotionGuard(drivers.motors, watchdog_s=watchdog_s) as guard:
        for pwm in _ramp(math.ceil(1.0 / step - 1e-9), step):
            start = drivers.encoders.ticks()
            drivers.motors.apply(Motion(action, pwm))
            t_step = clock.now_s()
            for j in range(1, polls + 1):
                clock.wait_until(t_step + min(j / hz, window_s))
                guard.feed()
                now = drivers.encoders.ticks()
                counted = (abs(int(now[0]) - int(start[0])), abs(int(now[1]) - int(start[1])))
                best = (max(best[0], counted[0]), max(best[1], counted[1]))
                if stop_cm is not None and action == "forward":
                    _check_ahead(drivers, stop_cm, pwm)
                if min(counted) >= 1:
                    found = (pwm, counted)
                    break
            if found is not None:
                break
    ramp_s = clock.now_s() - t0
    clock.wait_until(clock.now_s() + settle_s)
    if found is None:
        silent = [side for side, n in zip(("left", "right"), best) if n == 0]
        which = " and ".join(silent) + (" wheels" if len(silent) == 2 else " wheel")
        raise CalibrationError(
            f"no dead band found: the {which} never counted while {_RAMPED[action]} at PWM up to 1.0 "
            f"(at most {best[0]} ticks left, {best[1]} right in {window_s:g} s); check the motors' power and "
            f"wiring and the encoders (btnav doctor --move drives each wheel)"
        )
    return DeadBand(action=action, pwm=found[0], ticks=found[1], step=step, window_s=window_s, ramp_s=ramp_s)
