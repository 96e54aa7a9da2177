"""Conditions that guard a branch of the tree: they never act, they only let it run or stop it."""

from __future__ import annotations

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours.base import MissionBehaviour, leash_at, surely_in_cell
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
    """SUCCESS when the robot is surely in the key point's cell (its belief there, ``SURE_SDS`` spreads inside
    the cell on both axes, the map still fitting the readings, a recent position fix, and those readings
    ruling out the cells next door: ``surely_in_cell``);
    FAILURE otherwise: a visit only counts where the robot truly is, so the step drives on to the centre, or
    relocalises, before it claims one."""

    READS = (bb.CELL, bb.OFFSET_CM, bb.POSE_SD_RC_CM, bb.LOST_S, bb.FIX_CM, bb.FIX_LEASH, bb.EDGE_NATS)
    PORTS = (KEY_POINT,)
    NAME = "At {kp}?"

    def update(self) -> Status:
        kp = self.port("kp")
        here, there = self.get(bb.CELL), self.mission.keypoints[kp]
        sd_row, sd_col = self.get(bb.POSE_SD_RC_CM)
        sure = surely_in_cell(
            self.mission,
            self.get(bb.OFFSET_CM),
            (sd_row, sd_col),
            self.get(bb.LOST_S),
            self.get(bb.FIX_CM),
            leash_at(self.get(bb.FIX_LEASH), here),
            self.get(bb.EDGE_NATS),
        )
        if here == there and sure:
            self.feedback_message = f"at {kp}"
            return Status.SUCCESS
        self.feedback_message = f"at {here} ± {max(sd_row, sd_col):.0f} cm, not surely at {kp} {there}"
        return Status.FAILURE
