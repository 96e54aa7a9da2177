"""Turning in place toward a bearing: a small controller with a typed result, shared by AlignHeading and
the TryTurn recoveries (pure: no py_trees, no blackboard).

Real motors and compasses make this harder than "turn until within the band": a motor below its dead
band does not turn at all, a robot coasts past the band after the stop, and a compass updates only a
few times a second. So the turn never goes below its ``min_pwm``; a turn whose heading has not moved
for ``STALL_S`` raises its PWM, and fails as STALLED when even that does not move it (a stalled motor, or
a compass stuck on one value); after stopping inside the band it waits ``SETTLE_S`` and judges the band
again on a fresh reading; and it halves the PWM after each overshoot, settling after a few swings on
the side of the band nearer the bearing when the robot cannot land inside it.
"""

from __future__ import annotations

from enum import Enum
from typing import NamedTuple

from btnav.angles import signed_diff_deg
from btnav.behaviours.ports import tunable
from btnav.motion import STOP, Motion

__all__ = ["TURN_PORTS", "TurnParams", "TurnState", "TurnStep", "Turner", "adapt_gain"]

#: The ports of a behaviour that turns in place (AlignHeading, Relocalise, the TryTurn recoveries), as
#: TurnParams.
TURN_PORTS = (
    tunable("tolerance_deg", "heading_tolerance_deg"),
    tunable("pwm", "turn_pwm"),
    tunable("min_pwm", "min_turn_pwm"),
    tunable("compass_timeout_s", "compass_timeout_s"),
)


class TurnParams(NamedTuple):
    """How a turn is made: the band it ends in, its PWM and the least PWM, and how long the compass may
    be unreadable (the values of a node's TURN_PORTS)."""

    tolerance_deg: float
    pwm: float
    min_pwm: float
    compass_timeout_s: float


#: How far one tick's speed error moves a PWM gain (a tenth: it settles in about ten ticks).
GAIN_RATE = 0.1
#: Gains stay within these bounds (a motor cannot do better than full PWM, and never needs a tenth of it).
GAIN_MIN, GAIN_MAX = 0.3, 4.0


def adapt_gain(gain: float, measured: float, target: float) -> float:
    """The PWM gain a step closer to the one at which the motors do ``target`` (cm/s or deg/s): a slow
    motor (a dead band, a worn gearbox) gets more PWM, a fast one less."""
    if target <= 0.0:
        return gain
    error = (target - abs(measured)) / target
    return min(GAIN_MAX, max(GAIN_MIN, gain * (1.0 + GAIN_RATE * max(-1.0, min(1.0, error)))))


class TurnState(Enum):
    """Where a turn stands after one step."""

    TURNING = "turning"  #: rotating toward the target
    SETTLING = "settling"  #: stopped inside the band, waiting for a fresh reading to confirm it
    ALIGNED = "aligned"  #: within the tolerance, stopped
    WAITING = "waiting"  #: the compass is unreadable; stopped, still within compass_timeout_s
    LOST = "lost"  #: the compass has been unreadable for compass_timeout_s
    STALLED = "stalled"  #: the heading did not move while turning, even at a raised PWM


class TurnStep(NamedTuple):
    """One step of a turn: the state, the motor command, the signed error (None when the compass is
    unreadable; positive means turn right) and how long the compass has been unreadable."""

    state: TurnState
    motion: Motion
    error_deg: float | None
    unreadable_s: float = 0.0


class Turner:
    """Turns the robot in place toward ``target_deg`` by the shorter way."""

    #: A heading that moves less than STALL_DEG in STALL_S while turning is a stalled turn.
    STALL_S = 0.5
    STALL_DEG = 1.0
    #: Further than this from the target, a change of side is noise across 180°, not an overshoot.
    FAR_DEG = 120.0
    #: A stalled turn raises its PWM by this factor, at most this many times, before it fails.
    STALL_BOOST = 1.5
    STALL_BOOSTS = 2
    #: After stopping inside the band, wait this long and judge the band again (coasting, compass lag).
    SETTLE_S = 0.1
    SETTLE_AFTER_SWINGS = 3
    SETTLE_MAX_DEG = 15.0

    def __init__(self, params: TurnParams, target_deg: float, gain: float = 1.0, min_pwm: float | None = None) -> None:
        """``gain`` scales ``params.pwm`` (a learned motor gain); ``min_pwm`` is the floor learned so far (the
        PWM that last got a stalled turn moving), never below ``params.min_pwm``; :attr:`min_pwm` afterwards
        says what this turn learned."""
        self.params = params
        self.target_deg = target_deg
        floor = params.min_pwm if min_pwm is None else max(params.min_pwm, min_pwm)
        self.pwm = min(1.0, max(params.pwm * gain, floor))
        self.min_pwm = min(floor, 1.0)
        self.last_error: float | None = None
        self.swings = 0
        self.boosts = 0  # PWM raises over the whole turn
        self.stalled_boosts = 0  # ... since the wheels last moved
        self.unreadable_since: float | None = None
        self.settling_since: float | None = None
        self.still_heading: float | None = None  # the heading when it last moved, while turning
        self.still_ticks: tuple[int, int] | None = None  # the encoder counts when they last moved
        self.still_since = 0.0
        self.turning_since: float | None = None  # when this turn last started moving toward its target

    def step(self, heading_deg: float | None, now_s: float, ticks: tuple[int, int] | None = None) -> TurnStep:
        """One tick of the turn; with ``ticks`` (the encoders' counts) a stall is wheels that do not turn,
        which a noisy compass cannot hide, else a heading that does not move."""
        p = self.params
        if heading_deg is None:
            self.unreadable_since = now_s if self.unreadable_since is None else self.unreadable_since
            waited = now_s - self.unreadable_since
            self.still_heading = None
            state = TurnState.LOST if waited >= p.compass_timeout_s else TurnState.WAITING
            return TurnStep(state, STOP, None, waited)
        self.unreadable_since = None
        error = signed_diff_deg(self.target_deg, heading_deg)
        if abs(error) <= p.tolerance_deg:
            return self._in_band(error, now_s)
        self.settling_since = None
        if self.last_error is not None and abs(error) > self.FAR_DEG and (error > 0) != (self.last_error > 0):
            error = self.last_error  # nearly opposite the target: keep turning the way it started
        if self.last_error is not None and (error > 0) != (self.last_error > 0):
            self.pwm = max(self.pwm / 2, self.min_pwm)
            self.swings += 1
            nearer = abs(error) <= abs(self.last_error) and abs(error) <= self.SETTLE_MAX_DEG
            if self.swings >= self.SETTLE_AFTER_SWINGS and nearer:
                return TurnStep(TurnState.ALIGNED, STOP, error)
        self.last_error = error
        if self._stalled(heading_deg, now_s, ticks):
            return TurnStep(TurnState.STALLED, STOP, error)
        if self.turning_since is None:
            self.turning_since = now_s
        return TurnStep(TurnState.TURNING, Motion("right" if error > 0 else "left", self.pwm), error)

    def _in_band(self, error: float, now_s: float) -> TurnStep:
        if self.last_error is None:  # already aligned before turning at all
            return TurnStep(TurnState.ALIGNED, STOP, error)
        if self.settling_since is None:
            self.settling_since = now_s
        if now_s - self.settling_since >= self.SETTLE_S:
            return TurnStep(TurnState.ALIGNED, STOP, error)
        self.still_heading = self.still_ticks = None
        return TurnStep(TurnState.SETTLING, STOP, error)

    def _stalled(self, heading_deg: float, now_s: float, ticks: tuple[int, int] | None) -> bool:
        """Track whether the wheels (or, without encoders, the heading) move while turning; raise the PWM
        when they do not; True when even the raised PWM did not move them."""
        if ticks is not None:
            moved = self.still_ticks is None or ticks != self.still_ticks
            self.still_ticks = ticks
        else:
            moved = (
                self.still_heading is None or abs(signed_diff_deg(heading_deg, self.still_heading)) >= self.STALL_DEG
            )
            if moved:
                self.still_heading = heading_deg
        if moved:
            if self.stalled_boosts:  # a raised PWM moved it: the turn's floor is at least that much
                self.min_pwm = max(self.min_pwm, self.pwm)
                self.stalled_boosts = 0
            self.still_since = now_s
            return False
        if now_s - self.still_since < self.STALL_S:
            return False
        if self.stalled_boosts >= self.STALL_BOOSTS:
            return True
        self.boosts += 1
        self.stalled_boosts += 1
        self.pwm = min(1.0, max(self.pwm * self.STALL_BOOST, self.min_pwm))
        self.still_since = now_s
        return False
