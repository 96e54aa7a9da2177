"""Behaviour trees built from a mission."""

from btnav.trees.mission import create_mission_tree

__all__ = ["create_mission_tree"]
