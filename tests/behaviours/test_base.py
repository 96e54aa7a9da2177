"""MissionBehaviour's ports: the mission's values by default, an override per node, checked, declared to py_trees."""

from __future__ import annotations

import dataclasses

import pytest
from py_trees.common import Status
from py_trees.ports import CONST_PREFIX

from btnav import blackboard as bb
from btnav.behaviours import (
    AlignHeading,
    Drive,
    MarkVisited,
    ObstacleWait,
    PlanPath,
    Replan,
    RetryUntilTimeout,
    TryBack,
    TryLeft,
    TryRight,
)
from btnav.behaviours.ports import PortValueError
from btnav.formats.mission import BehaviourConfig
from btnav.testing import make_mission, set_leg, set_pose, tick

TUNED = (AlignHeading, Drive, ObstacleWait, Replan, RetryUntilTimeout, TryRight, TryLeft, TryBack)


def test_ports_default_to_the_missions_values():
    """Every tunable port reads the mission's behaviour value unless the node is given its own."""
    m = dataclasses.replace(make_mission(), behaviour=BehaviourConfig(obstacle_wait_s=7.0, forward_pwm=0.45))
    assert ObstacleWait(m).port("wait_s") == 7.0
    assert Drive(m).port("pwm") == 0.45
    assert AlignHeading(m).port("tolerance_deg") == m.behaviour.heading_tolerance_deg
    for cls in TUNED:
        node = cls(m)
        for port in cls.PORTS:
            assert node.port(port.name) == getattr(m.behaviour, port.field)


def test_an_override_changes_one_node_only(mission):
    """ObstacleWait(wait_s=1) gives up after 1 s while a sibling keeps the mission's 5 s."""
    set_leg((0, 0), (0, 1))
    bb.put(bb.RANGE_EXPLAINED, 0.0)  # something the map does not have
    short, usual = ObstacleWait(mission, wait_s=1), ObstacleWait(mission)
    assert tick(short, range_cm=40.0, now_s=0.0) == Status.RUNNING
    assert tick(short, range_cm=40.0, now_s=1.0) == Status.FAILURE
    assert tick(usual, range_cm=40.0, now_s=1.0) == Status.RUNNING
    assert "/ 5 s" in usual.feedback_message


def test_drive_drives_at_its_own_pwm(mission):
    """The pwm port is the forward command's PWM (before the speed has taught the drive a gain)."""
    set_leg((0, 0), (0, 1))
    set_pose(0.0, 0.0, 90.0)
    assert tick(Drive(mission, pwm=0.35), range_cm=400.0, ticks=(0, 0), now_s=0.0) == Status.RUNNING
    assert bb.get(bb.MOTION).pwm == 0.35


@pytest.mark.parametrize(
    ("cls", "ports", "wanted"),
    [
        (ObstacleWait, {"wait_s": -1}, "-1 is out of range; it must be >= 0"),
        (AlignHeading, {"tolerance_deg": 20}, "20 is out of range; it must be > 0 and <= 15"),
        (Drive, {"pwm": "fast"}, "expected a number, got 'fast'"),
        (Drive, {"pwm": float("nan")}, "expected a finite number"),
    ],
)
def test_a_bad_override_is_refused(mission, cls, ports, wanted):
    """A value of the wrong type or outside the mission field's limits is a PortValueError saying why."""
    with pytest.raises(PortValueError, match=wanted.replace("?", r"\?")):
        cls(mission, **ports)


def test_an_unknown_port_is_refused_naming_the_ports(mission):
    """A keyword that is no port of the behaviour is a TypeError listing the ports it has."""
    with pytest.raises(TypeError, match="ObstacleWait has no port 'wait' .its ports: wait_s."):
        ObstacleWait(mission, wait=3)


def test_names_mention_their_key_point(mission):
    """PlanPath and MarkVisited are named after their key point; without one they cannot be built."""
    assert PlanPath(mission, kp="far").name == "Plan path to far"
    assert MarkVisited(mission, kp="far").name == "Mark far visited"
    with pytest.raises(TypeError, match="needs its port kp"):
        PlanPath(mission)


def test_ports_are_declared_to_py_trees(mission):
    """INPUT_PORTS mirrors PORTS (typed, documented; kp required, tunables not), and the classes are registered."""
    import py_trees.ports

    registry = py_trees.ports.get_ports_registry()
    assert ObstacleWait.INPUT_PORTS["wait_s"].data_type is float
    assert "obstacle_wait_s" in ObstacleWait.INPUT_PORTS["wait_s"].description
    assert PlanPath.INPUT_PORTS["kp"].required and not ObstacleWait.INPUT_PORTS["wait_s"].required
    assert registry["ObstacleWait"] is ObstacleWait and "TryTurn" not in registry and "MissionBehaviour" not in registry


def test_setup_ports_takes_the_parsers_constants(mission):
    """The XML parser hands a port a constant key; the value is decoded once and checked."""
    wait = ObstacleWait(mission)
    wait.setup_ports({"wait_s": f"/Visit a/{CONST_PREFIX}2__DOT__5"})
    assert wait.port("wait_s") == 2.5
    with pytest.raises(PortValueError, match="holds no value"):
        wait.setup_ports({"wait_s": "/some/key"})
