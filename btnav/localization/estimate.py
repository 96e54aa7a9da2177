"""What a localizer reports: the pose in cell units, its spread, the compass bias, and how well it fits."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from btnav.planning.grid import Cell


@dataclass(frozen=True)
class PoseEstimate:
    """The believed pose: cell (r, c) has its centre at (r, c); theta 0 = map-forward, clockwise, degrees."""

    row: float
    col: float
    theta_deg: float
    sd_cm: float  #: spread of the position along its worst axis
    theta_sd_deg: float
    bias_deg: float  #: the compass reads the bearing of theta plus this
    bias_sd_deg: float
    scale: float  #: body travel per wheel travel (1 - slip)
    fit: float  #: how well recent range readings fit the map here, 0 (not at all) to 1 (as well as ever)
    cov_cm2: tuple[float, float, float] = (0.0, 0.0, 0.0)  #: (var row, var col, cov row-col) of the position

    def sd_across_cm(self, direction: tuple[int, int]) -> float:
        """Spread of the position across a map direction (d_row, d_col): sideways to a run that way."""
        vr, vc, rc = self.cov_cm2
        across_r, across_c = -direction[1], direction[0]
        var = vr * across_r * across_r + vc * across_c * across_c + 2.0 * rc * across_r * across_c
        return float(var) ** 0.5 if var > 0 else 0.0

    @property
    def cell(self) -> Cell:
        """The cell the estimate lies in."""
        return (int(round(self.row)), int(round(self.col)))

    def offset_cm(self, cell_cm: float) -> tuple[float, float]:
        """(d_row, d_col) displacement from the centre of :attr:`cell`, in cm."""
        r, c = self.cell
        return ((self.row - r) * cell_cm, (self.col - c) * cell_cm)


class Localizer(Protocol):
    """What the robot needs from a filter; the particle and the histogram filters both provide it."""

    def reset(self, row: float, col: float, theta_deg: float, *, sd_cm: float = ..., sd_deg: float = ...) -> None:
        """Believe the robot stands at (row, col) facing ``theta_deg``, give or take the spreads."""

    def update(
        self,
        now_s: float,
        ticks: tuple[int, int] | None,
        heading_deg: float | None,
        range_cm: float | None,
        pwm: float = ...,
        forward: bool = ...,
    ) -> None:
        """One tick's readings (None: unreadable); ``pwm`` the motors ran at since the last tick, and whether
        they drove ``forward``."""

    def estimate(self) -> PoseEstimate:
        """The current belief."""

    def explained(self, range_cm: float) -> float:
        """Probability that the static map explains ``range_cm`` read now, given the belief's spread."""

    def spread(self, radius_cells: float | None = None) -> None:
        """Widen the belief over ``radius_cells`` around the estimate (relocalisation)."""
