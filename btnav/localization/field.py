"""How far the compass's error wanders from place to place, learned from what the compass and the wheels
disagree on.

Over a straight drive the wheels' turn (the encoders' difference) and the compass's turn should agree; the
compass's bearing wanders with the floor's field, an Ornstein-Uhlenbeck walk of spread ``sd`` and
correlation length ``L``, which differs between two points ``s`` apart by a variance ``2 sd^2 (1 -
exp(-s / L))``. So the disagreement ``D`` between the compass's and the wheels' turn over a drive, less the
compass's own noise at either end, is one sample of that: ``sd^2 ~ (D^2 - 2 noise^2) / (2 (1 - exp(-s /
L)))``. Encoders that miss or double-count edges add to ``D`` as well, and are not told apart: either way
the heading is less certain than the prior says, and the particles' heading errors must walk wider. The
samples are averaged over the drives; the drive under way counts as soon as it says more than the average
(a compass worse than believed must widen the belief before the drive that shows it ends in a wall). The
prior is the floor: a robot whose compass agrees with its wheels keeps the spread the filter was given, so
the ideal robot is not slowed by a caution the budget one needs.
"""

from __future__ import annotations

import math

from btnav.localization.heading import wrap180

#: A drive shorter than this says too little about the field to count.
MIN_DRIVE_CM = 30.0
#: How far one drive's sample moves the average.
LEARN = 0.25


class FieldSpread:
    """The spread (degrees, map angle) of the compass's error from place to place, learned drive by drive
    (``prior_sd_deg`` at least), over a correlation length ``length_cm``, with ``noise_sd_deg`` of white noise
    on each reading."""

    def __init__(self, prior_sd_deg: float, length_cm: float, noise_sd_deg: float) -> None:
        self.prior_var = prior_sd_deg**2
        self.var = self.prior_var  #: the average over the drives so far
        self.length_cm = length_cm
        self.noise_var = noise_sd_deg**2
        self._start: tuple[float, float, float] | None = None  # (compass, wheels, driven) at the drive's start
        self._drive_var: float | None = None  # what the drive under way says so far (None: nothing yet)

    @property
    def sd_deg(self) -> float:
        """The spread to believe now: the average, or the drive under way when it says more, never below the
        prior."""
        return math.sqrt(max(self.var, self._drive_var or 0.0, self.prior_var))

    def observe(self, compass_deg: float, wheels_deg: float, driven_cm: float) -> None:
        """A fresh compass reading (map angle) while driving forward, with the wheels' turn and the distance
        driven so far (both cumulative)."""
        if self._start is None:
            self._start = (compass_deg, wheels_deg, driven_cm)
            return
        c0, w0, s0 = self._start
        s = driven_cm - s0
        if s < MIN_DRIVE_CM:
            return
        d = wrap180((compass_deg - c0) - (wheels_deg - w0))
        self._drive_var = max(d * d - 2.0 * self.noise_var, 0.0) / (2.0 * (1.0 - math.exp(-s / self.length_cm)))

    def end_drive(self) -> None:
        """The drive is over: its sample into the average (when it was long enough to be one)."""
        if self._drive_var is not None:
            self.var += LEARN * (self._drive_var - self.var)
        self._start = None
        self._drive_var = None
