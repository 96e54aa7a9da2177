"""The numbers of the localization models, with where each default comes from.

Distances in cm, angles in degrees, times in seconds. The filter does not know which robot it runs on, so
each prior spans the range from a perfect robot to the pessimistic end of the simulator's profiles
(missions/scenarios/ideal.yaml, paper-robot.yaml, budget-robot.yaml: the paper, the parts' datasheets
and the review they cite); ``docs/localization.md`` gives the figures they were measured with.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MotionNoise:
    """How far the wheel encoders may be wrong about how the body moved."""

    track_cm: float = 15.0  #: distance between the wheels (a turn in place of 90 deg rolls each wheel 11.8 cm)
    scale_mean: float = 0.98  #: body travel per wheel travel, the prior mean (slip makes it < 1: 0-4 %)
    scale_sd: float = 0.03  #: its prior spread, for the robot as a whole (learned over the drives)
    drive_sd: float = 0.05  #: ... and for each drive from a stop, until drives teach it (paper: 2.3 %, budget: 5 %)
    along_frac: float = 0.03  #: white noise on each tick's distance, as a fraction of it (bounce, missed edges)
    turn_frac: float = 0.04  #: sd of a turn's angle from the encoders, as a fraction of it (slip in turns)
    count_error_rate: float = 0.02  #: share of encoder edges missed or counted twice (no debounce: 0-3 %)
    quantum_share: float = 0.5  #: sd of a tick's wheel turn, in encoder counts of turn, while the counts move
    creep_cm_per_turn: float = 2.0  #: sideways creep of a turn in place, sd per quarter turn (a caster)


@dataclass(frozen=True)
class CompassNoise:
    """How the compass reading relates to the true heading: the four bearings, an offset, noise, lag."""

    sd_deg: float = 2.0  #: noise of one reading (HMC5883L: 1-2 deg; more near the motors)
    outlier: float = 0.02  #: probability that a reading is garbage (a steel door, a glitch)
    reset_deg: float = 35.0  #: a reading this far from the whole belief resets the headings to it
    motor_sd_deg: float = 4.0  #: prior spread of the offset the motors' current puts on it, per unit PWM
    bias_sd_deg: float = 2.0  #: spread of the offset about 0 (the bearings were measured on site with it)
    bias_length_m: float = 1.5  #: the floor's field changes over about this distance (steel shelving: 1-2 m)
    bias_turn_deg: float = 0.3  #: how much the offset may differ between headings, per quarter turn
    learn_share: float = 0.3  #: share of what the ultrasonic says about the offset that the heading takes


@dataclass(frozen=True)
class RangeNoise:
    """The beam model of the ultrasonic: a hit on the map, an unexpected nearer object, a miss, noise."""

    sd_cm: float = 3.0  #: noise of a reading of the map (HC-SR04: 1-2 cm; the table adds its own error)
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
    median_of: int = 3  #: pings in the driver's median (btnav's HC-SR04 driver: queue_len 3)


@dataclass(frozen=True)
class FilterParams:
    """Sample sizes, update rules and recovery of the filters."""

    n_min: int = 150  #: fewest particles (KLD sampling never goes below; the count while tracking)
    n_max: int = 2000  #: most particles (a spread belief)
    kld_err: float = 0.05  #: KLD sampling: largest distance between the sample and the belief (AMCL: 0.05)
    kld_z: float = 2.326  #: KLD sampling: its upper normal quantile (AMCL's 0.99)
    kld_bin_cm: float = 10.0  #: KLD bins in position
    kld_bin_deg: float = 5.0  #: KLD bins in heading
    resample_ess: float = 0.5  #: resample when the effective sample size falls below this share
    update_min_cm: float = 5.0  #: a range reading is used once the robot drove this far since the last one
    update_min_deg: float = 5.0  #: ... or turned this far
    still_update_s: float = 1.0  #: ... or stood still this long
    alpha_slow: float = 0.002  #: long-term average of how well readings fit (augmented MCL's w_slow)
    alpha_fast: float = 0.1  #: short-term average (w_fast); the estimate's fit is fast over slow
    recovery_radius_cells: float = 1.5  #: ``spread`` draws particles within this of the estimate
    alias_windows: tuple[int, ...] = (24, 48)  #: the alias check weighs the newest this many readings ...
    alias_every: int = 2  #: ... every this many readings ...
    alias_unexplained: int = 2  #: ... when at least this many of the 48 the map did not explain ...
    alias_sd_cm: float = 15.0  #: ... and the belief is spread less than this (a wider one holds both) ...
    alias_nats: float = 20.0  #: ... and a belief a cell off that explains them better by this much wins ...
    alias_quiet_cells: float = 2.0  #: ... except this near where the belief was last spread
    #: The edge check (a claim's) weighs at most this many of the newest readings: enough for a trip's fix
    #: and its way back (a sweep is 72; 48 lost the fix on the way back and the trip was for nothing)
    edge_readings: int = 192
    sub: int = 8  #: range table lattice: points per cell side (7.6 cm on 2 ft cells)
    bins: int = 288  #: range table headings (1.25 deg)
    table_cells: int = 192  #: range table: cells kept (least recently used dropped)
    fill_budget_rays: int = 1000  #: range table: rays cast in one tick at most (about 0.6 ms here) ...
    fill_budget_spread_rays: int = 8000  #: ... while the belief is spread (a relocalisation: blind without it)


@dataclass(frozen=True)
class LocalizationParams:
    """All the numbers of a filter."""

    motion: MotionNoise = MotionNoise()
    compass: CompassNoise = CompassNoise()
    range: RangeNoise = RangeNoise()
    filter: FilterParams = FilterParams()
