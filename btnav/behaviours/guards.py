"""Conditions that guard a branch of the tree: they never act, they only let it run or stop it."""

from __future__ import annotations

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours.base import MissionBehaviour
from btnav.behaviours.ports import KEY_POINT

__all__ = ["AtKeyPoint", "NoFault"]


class NoFault(MissionBehaviour):
    """SUCCESS while no fault has ended the mission; FAILURE with the fault itself as feedback."""

    READS = (bb.FAULT,)
    NAME = "No fault?"

    def update(self) -> Status:
        fault = self.get(bb.FAULT)
        if fault:
            self.feedback_message = fault
            return Status.FAILURE
        self.feedback_message = "no fault"
        return Status.SUCCESS


class AtKeyPoint(MissionBehaviour):
    """SUCCESS when ``/robot/cell`` is the key point's cell; FAILURE (the robot is elsewhere) otherwise."""

    READS = (bb.CELL,)
    PORTS = (KEY_POINT,)
    NAME = "At {kp}?"

    def update(self) -> Status:
        kp = self.port("kp")
        here, there = self.get(bb.CELL), self.mission.keypoints[kp]
        self.feedback_message = f"at {kp}" if here == there else f"at {here}, not at {kp} {there}"
        return Status.SUCCESS if here == there else Status.FAILURE
