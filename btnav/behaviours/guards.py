"""Conditions that guard a branch of the tree: they never act, they only let it run or stop it."""

from __future__ import annotations

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours.base import MissionBehaviour, near_centre_cm
from btnav.behaviours.ports import KEY_POINT, tunable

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
    """SUCCESS when the robot is in the key point's cell, near its centre, and sure of it: a visit only
    counts where the robot truly is, so an unsure belief relocalises before it claims one."""

    READS = (bb.CELL, bb.OFFSET_CM, bb.POSE_SD_CM, bb.LOST_S)
    PORTS = (KEY_POINT, tunable("relocalise_sd_cm", "relocalise_sd_cm"))
    NAME = "At {kp}?"

    def update(self) -> Status:
        kp = self.port("kp")
        here, there = self.get(bb.CELL), self.mission.keypoints[kp]
        offset, sd = self.get(bb.OFFSET_CM), self.get(bb.POSE_SD_CM)
        near = near_centre_cm(self.mission, sd)
        sure = sd <= self.port("relocalise_sd_cm") and self.get(bb.LOST_S) == 0.0
        if here == there and abs(offset[0]) <= near and abs(offset[1]) <= near and sure:
            self.feedback_message = f"at {kp}"
            return Status.SUCCESS
        self.feedback_message = f"at {here} ± {sd:.0f} cm, not surely at {kp} {there}"
        return Status.FAILURE
