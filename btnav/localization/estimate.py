"""What a localizer reports: the pose in cell units, its spread, the compass bias, and how well it fits."""

from __future__ import annotations

from dataclasses import dataclass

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

    @property
    def cell(self) -> Cell:
        """The cell the estimate lies in."""
        return (int(round(self.row)), int(round(self.col)))

    def offset_cm(self, cell_cm: float) -> tuple[float, float]:
        """(d_row, d_col) displacement from the centre of :attr:`cell`, in cm."""
        r, c = self.cell
        return ((self.row - r) * cell_cm, (self.col - c) * cell_cm)
