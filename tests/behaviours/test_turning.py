"""The turn controller alone: typed steps, the PWM floor, settling on a fresh reading, stalls, a lost compass."""

from __future__ import annotations

import pytest

from btnav.behaviours.turning import Turner, TurnParams, TurnState
from btnav.formats.mission import BehaviourConfig
from btnav.motion import STOP, Motion

_B = BehaviourConfig()
CONFIG = TurnParams(_B.heading_tolerance_deg, _B.turn_pwm, _B.min_turn_pwm, _B.compass_timeout_s)


def test_turns_the_shorter_way_at_turn_pwm():
    """From 10° to a target of 350° the shorter way is left, at turn_pwm, with the signed error."""
    step = Turner(CONFIG, 350.0).step(10.0, 0.0)
    assert step.state == TurnState.TURNING and step.motion == Motion("left", CONFIG.pwm)
    assert step.error_deg == -20.0


def test_already_inside_the_band_is_aligned_at_once():
    """A heading inside the tolerance before any turn: ALIGNED, stopped, no settling needed."""
    step = Turner(CONFIG, 80.0).step(81.5, 0.0)
    assert step.state == TurnState.ALIGNED and step.motion == STOP


def test_after_turning_it_settles_before_it_is_aligned():
    """Reaching the band stops the robot; ALIGNED only SETTLE_S later on a reading still inside."""
    turner = Turner(CONFIG, 80.0)
    turner.step(60.0, 0.0)
    assert turner.step(79.0, 0.05).state == TurnState.SETTLING
    assert turner.step(79.5, 0.10).state == TurnState.SETTLING
    assert turner.step(79.5, 0.05 + Turner.SETTLE_S).state == TurnState.ALIGNED


def test_overshoots_halve_the_pwm_down_to_the_floor():
    """Each overshoot halves the PWM, never below min_turn_pwm."""
    config = CONFIG._replace(pwm=0.8, min_pwm=0.3)
    turner = Turner(config, 80.0)
    turner.step(60.0, 0.0)
    assert turner.step(100.0, 0.05).motion == Motion("left", 0.4)
    assert turner.step(60.0, 0.10).motion == Motion("right", 0.3)


def test_a_heading_that_does_not_move_raises_the_pwm_then_stalls():
    """Turning with the heading stuck: the PWM rises STALL_BOOSTS times, then the turn is STALLED."""
    turner = Turner(CONFIG, 90.0)
    t, pwms = 0.0, []
    state = turner.step(0.0, t).state
    while state == TurnState.TURNING and t < 10.0:
        t += 0.05
        step = turner.step(0.3, t)
        state = step.state
        pwms.append(step.motion.pwm)
    assert state == TurnState.STALLED
    assert sorted(set(pwms) - {0.0}) == pytest.approx([0.3, 0.45, 0.675])
    assert t < (Turner.STALL_BOOSTS + 1) * Turner.STALL_S + 0.2


def test_a_moving_heading_never_stalls():
    """A slow but moving turn (1.5° per tick) keeps turning at its PWM."""
    turner = Turner(CONFIG, 170.0)
    for k in range(60):
        step = turner.step(1.5 * k, 0.05 * k)
        assert step.state == TurnState.TURNING and step.motion.pwm == CONFIG.pwm


def test_an_unreadable_compass_waits_then_is_lost():
    """No heading: stopped and WAITING with the time waited, LOST once compass_timeout_s has passed."""
    turner = Turner(CONFIG, 90.0)
    assert turner.step(None, 1.0).state == TurnState.WAITING
    step = turner.step(None, 1.0 + CONFIG.compass_timeout_s)
    assert step.state == TurnState.LOST and step.motion == STOP and step.unreadable_s == CONFIG.compass_timeout_s
