"""Planning, pure and numpy-only: grid paths by A*, key-point distances by BFS, tours, and routes."""

from btnav.planning.astar import astar
from btnav.planning.distances import UNREACHABLE, distance_field, distance_matrix
from btnav.planning.grid import Grid
from btnav.planning.route import Leg, Route, plan_route, replan
from btnav.planning.tsp import Tour, solve_tour

__all__ = [
    "UNREACHABLE",
    "Grid",
    "Leg",
    "Route",
    "Tour",
    "astar",
    "distance_field",
    "distance_matrix",
    "plan_route",
    "replan",
    "solve_tour",
]
