"""The numbers of the localization models, with where each default comes from.

Distances in cm, angles in degrees, times in seconds. The defaults fit the paper's robot (HC-SR04, HMC5883L,
20-slot encoder discs, PWM 0.6 forward) and were tuned on recorded traces by ``bench/localization.py``;
``docs/localization.md`` gives the figures.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MotionNoise:
    """How far the wheel encoders may be wrong about how the body moved."""

    track_cm: float = 15.0  #: distance between the wheels (a turn in place of 90 deg rolls each wheel 11.8 cm)
    along_frac: float = 0.2  #: sd of the distance driven in one tick, as a fraction of it (bounce, missed edges)
    scale_mean: float = 0.98  #: body travel per wheel travel, the prior mean (slip makes it < 1)
    scale_sd: float = 0.025  #: its prior spread: a robot that slips 5 % is within 1.2 sd
    scale_walk_per_m: float = 0.02  #: how fast the slip may change (floor, battery), per sqrt(metre)
    turn_frac: float = 0.15  #: sd of a turn's angle from the encoders, as a fraction of it (track, slip)
    heading_walk_deg_per_m: float = 3.0  #: unmodelled veer while driving, per sqrt(metre)
    count_error_rate: float = 0.02  #: share of encoder edges missed or counted twice (no debounce: 0.5-3 %)
    creep_cm_per_turn: float = 1.5  #: sideways creep of a turn in place, sd per quarter turn
    hold_cm: float = 0.0  #: sd of motion per tick while the encoders stand still (0: standing is standing)


@dataclass(frozen=True)
class CompassNoise:
    """How the compass reading relates to the true heading: the four bearings, a bias, noise, glitches, lag."""

    sd_deg: float = 2.0  #: noise of one reading (HMC5883L: about 1 deg; more with motor current)
    outlier: float = 0.03  #: probability that a reading is garbage (a steel door, a glitch)
    reset_deg: float = 30.0  #: a reading this far from the whole belief resets the headings to it
    hold_ticks: float = 0.7  #: a held reading (15 Hz under a 20 Hz loop) is this many ticks old, on average
    motor_sd_deg: float = 2.5  #: prior spread of the offset the motors' current puts on it, per unit PWM
    lag_s: float = 0.0  #: how old a reading is when it arrives (HMC5883L at 15 Hz: up to 0.067 s)
    bias_sd_deg: float = 3.0  #: spread of the bias about 0 (the bearings were measured on site with it)
    bias_length_m: float = 2.0  #: the floor's field changes over about this distance (steel shelving)
    bias_turn_deg: float = 0.3  #: how much the bias may differ between headings, per quarter turn


@dataclass(frozen=True)
class RangeNoise:
    """The beam model of the ultrasonic: a hit on the map, an unexpected nearer object, a miss, noise."""

    sd_cm: float = 3.0  #: noise of a reading of the map (HC-SR04: about 1 cm; the table adds its own error)
    far_sd_per_cm: float = 0.08  #: extra sd per cm beyond ``trusted_cm`` (the paper: unreliable past 1 m)
    trusted_cm: float = 100.0  #: readings up to here are as good as the datasheet says
    model_jump: float = 1.0  #: weight of the table's own uncertainty (a cone edge grazing a wall)
    z_hit: float = 0.80  #: share of readings that see the static map
    z_short: float = 0.12  #: share that see something nearer the map does not have (people, bags)
    z_max: float = 0.04  #: share that come back at the longest range (an echo lost at a grazing wall)
    z_rand: float = 0.04  #: share that are anything at all
    short_scale_cm: float = 150.0  #: an unexpected object is nearer than this, typically (1 / lambda_short)
    max_width_cm: float = 5.0  #: readings within this of the reach count as "at the longest range"
    reach_cm: float = 400.0  #: the longest range the sensor reports (HC-SR04: 4 m)
    grazing_deg: float = 45.0  #: a ray meeting a smooth wall flatter than this hears no echo from it ...
    glance_echo: float = 0.5  #: ... unless it does (rough walls, other sensors): the hit's share for that
    lag_s: float = 0.08  #: how old a reading is (gpiozero median of 3 pings 60 ms apart: 0.06-0.12 s)


@dataclass(frozen=True)
class FilterParams:
    """Sample sizes, update rules and recovery of the filters."""

    n_min: int = 200  #: fewest particles (KLD sampling never goes below)
    n_max: int = 3000  #: most particles (a spread belief)
    kld_err: float = 0.05  #: KLD sampling: largest distance between the sample and the belief (AMCL: 0.05)
    kld_z: float = 2.326  #: KLD sampling: its upper normal quantile (AMCL's 0.99)
    kld_bin_cm: float = 10.0  #: KLD bins in position
    kld_bin_deg: float = 5.0  #: KLD bins in heading
    resample_ess: float = 0.5  #: resample when the effective sample size falls below this share
    update_min_cm: float = 4.0  #: a range reading is used once the robot drove this far since the last one
    update_min_deg: float = 4.0  #: ... or turned this far
    still_update_s: float = 0.5  #: ... or stood still this long
    alpha_slow: float = 0.002  #: long-term average of how well readings fit (augmented MCL's w_slow)
    alpha_fast: float = 0.1  #: short-term average (w_fast); the estimate's fit is fast over slow
    recovery_radius_cells: float = 1.5  #: ``spread`` draws particles within this of the estimate
    sub: int = 8  #: range table lattice: points per cell side (7.6 cm on 2 ft cells)
    bins: int = 288  #: range table headings (1.25 deg)
    table_cells: int = 192  #: range table: cells kept (least recently used dropped)
    fill_budget_rays: int = 1000  #: range table: rays cast in one tick at most (about 0.6 ms here)


@dataclass(frozen=True)
class LocalizationParams:
    """All the numbers of a filter."""

    motion: MotionNoise = MotionNoise()
    compass: CompassNoise = CompassNoise()
    range: RangeNoise = RangeNoise()
    filter: FilterParams = FilterParams()
