"""The particle filter: it tracks a driven robot, knows how sure it is, and can widen its belief."""

from __future__ import annotations

import math

import numpy as np

from btnav.formats.scenario import SimRobotConfig
from btnav.localization.particles import ParticleFilter, kld_count
from btnav.motion import Motion
from tests.localization.drive import CELL, LOOP, drive, room_mission

MISSION = room_mission()


def make() -> ParticleFilter:
    b = MISSION.bearings
    return ParticleFilter(
        MISSION.grid.blocked,
        CELL,
        [b.forward, b.right, b.backward, b.left],
        MISSION.ticks_per_cell / CELL,
        seed=3,
    )


def run(f: ParticleFilter, robot: SimRobotConfig | None = None) -> list[float]:
    f.reset(6.0, 0.0, 0.0)
    errors = []
    for fr in drive(MISSION, LOOP, robot):
        f.update(fr.t, fr.ticks, fr.heading, fr.range_cm)
        est = f.estimate()
        errors.append(math.hypot(est.row - fr.truth[0], est.col - fr.truth[1]) * CELL)
    return errors


def test_tracks_a_robot_with_bias_and_slip() -> None:
    """Round the room with a 2 degree compass bias and 5 % slip the error stays within a few cm."""
    errors = run(make(), SimRobotConfig(compass_bias_deg=2.0, encoder_slip=0.05))
    assert np.median(errors) < 5.0
    assert max(errors) < 20.0


def test_estimate_is_in_cell_units() -> None:
    """Just after a reset the estimate is the cell, facing, and a spread of a few cm."""
    f = make()
    f.reset(6.0, 0.0, 90.0)
    est = f.estimate()
    assert est.cell == (6, 0)
    assert abs(est.row - 6.0) < 0.05 and abs(est.col) < 0.05
    assert abs((est.theta_deg - 90.0 + 180.0) % 360.0 - 180.0) < 1.0
    assert 1.0 < est.sd_cm < 6.0
    assert est.offset_cm(CELL) == ((est.row - 6.0) * CELL, est.col * CELL)


def test_the_map_explains_the_wall_not_a_person() -> None:
    """Facing the pillar ahead, its reading is explained; one half as far is an obstacle."""
    f = make()
    f.reset(3.0, 0.0, 90.0)
    for t in range(10):
        f.update(0.05 * t, (0, 0), float(MISSION.bearings.right), None)
    wall, _ = f.ahead(0.0)
    assert abs(wall - 1.5 * CELL) < 5.0  # from the centre of column 0 to the pillar's face at column 2
    assert f.explained(wall) > 0.9
    assert f.explained(0.5 * wall) < 0.1


def test_spread_widens_the_belief() -> None:
    """Relocalising spreads the particles over cells around the estimate."""
    f = make()
    f.reset(3.0, 5.0, 0.0)
    f.spread(1.5)
    assert f.estimate().sd_cm > 0.5 * CELL
    assert f.n == f.params.filter.n_max


def test_same_seed_same_belief() -> None:
    """Two filters with the same seed fed the same frames agree exactly (replay rebuilds the belief)."""
    assert run(make()) == run(make())


def test_kld_count_grows_with_the_bins() -> None:
    """More occupied bins need more particles."""
    counts = [kld_count(k, 0.05, 2.326) for k in (1, 2, 10, 100, 1000)]
    assert counts == sorted(counts) and counts[0] == 1


def open_floor_filter() -> ParticleFilter:
    """A filter in the middle of a floor 15 cells square with a wall along its top edge only."""
    blocked = np.zeros((15, 15), dtype=bool)
    blocked[0, :] = True
    return ParticleFilter(blocked, CELL, [0.0, 90.0, 180.0, 270.0], MISSION.ticks_per_cell / CELL, seed=3)


def test_a_far_box_the_map_lacks_is_no_contradiction() -> None:
    """Facing open floor (nothing within the sensor's reach), readings of a box 3.7 m off are nearer than
    the map puts anything: neither a contradiction nor a misfit, however far the reading's noise reaches."""
    f = open_floor_filter()
    f.reset(7.0, 7.0, 90.0)
    for t in range(40):
        f.update(1.1 * t, (0, 0), 90.0, 370.0 + t % 2)
        assert not f.contradicted_last
    assert f.readings > 10
    assert f.estimate().fit == 1.0


def test_a_reading_longer_than_the_wall_contradicts() -> None:
    """Facing the wall 1.8 m ahead, a reading of 3 m is what no person makes: the map contradicts it."""
    f = open_floor_filter()
    f.reset(3.0, 7.0, 0.0)
    f.update(0.0, (0, 0), 0.0, 300.0)
    f.update(1.1, (0, 0), 0.0, 301.0)
    assert f.contradicted_last


def sweep(belief: tuple[float, float]) -> ParticleFilter:
    """A filter that believes the robot stands at ``belief`` while it truly turns twice round in place at
    (4, 2) of the room, just below a pillar."""
    mission = room_mission(start=(4, 2))
    f = ParticleFilter(mission.grid.blocked, CELL, [350.0, 80.0, 170.0, 260.0], mission.ticks_per_cell / CELL, seed=3)
    f.reset(*belief, 0.0)
    for fr in drive(mission, [(Motion("right", 0.3), 8.0)]):
        f.update(fr.t, fr.ticks, fr.heading, fr.range_cm)
    return f


def test_a_belief_a_cell_off_is_found_out() -> None:
    """Believing itself a cell further from the pillar than it is, the robot reads the pillar nearer than
    the map puts anything and takes it for a person, so the belief never mends itself; the readings of a
    sweep as a whole say it is a cell off, and which way."""
    f = sweep((5.0, 2.0))
    assert f.aliased == (-1, 0)


def test_a_belief_in_the_right_cell_is_not_doubted() -> None:
    """The same sweep from the belief that is right raises no doubt."""
    assert sweep((4.0, 2.0)).aliased is None


def test_readings_of_a_wall_ahead_rule_out_the_cells_next_door_along_that_axis_only() -> None:
    """Standing in (3, 7) of the open floor facing the wall 2.5 cells up, readings of it rule out the robot
    standing just past the cell's top or bottom edge by far more than the claim's 3 nats; nothing says where
    along the wall it stands (0). Readings further back than the driving asked about do not count."""
    f = open_floor_filter()
    f.reset(3.0, 7.0, 0.0)
    wall_cm = 2.5 * CELL
    for t in range(6):
        f.update(1.1 * t, (0, 0), 0.0, wall_cm + 0.3 * (t % 2))
    rows, cols = f.edge_nats(3, 7, 0.05, 91.0)
    assert rows > 10.0 and abs(cols) < 0.5
    assert f.edge_nats(3, 7, 0.05, 0.0) == (rows, cols)  # standing: every reading is within no driving
    per_cm = MISSION.ticks_per_cell / CELL
    f.update(7.0, (int(100 * per_cm), int(100 * per_cm)), 0.0, None)  # a metre up toward the wall, blind
    assert f.edge_nats(2, 7, 0.05, 91.0) == (0.0, 0.0)


def test_the_edge_check_weighs_several_windows_of_driving_at_once() -> None:
    """Each window's nats are what the check over that window alone gives; a window reaching back past a
    metre of blind driving weighs the readings before it as well, which rule out the row next door more."""
    f = open_floor_filter()
    f.reset(3.0, 7.0, 0.0)
    for t in range(6):
        f.update(1.1 * t, (0, 0), 0.0, 2.5 * CELL + 0.3 * (t % 2))
    per_cm = MISSION.ticks_per_cell / CELL
    ticks = (int(100 * per_cm), int(100 * per_cm))
    f.update(7.0, ticks, 0.0, None)  # a metre up toward the wall, blind
    for t in range(3):
        f.update(8.1 + 1.1 * t, ticks, 0.0, 2.5 * CELL - 100.0)
    r, c = (int(round(v)) for v in (f.estimate().row, f.estimate().col))
    whole, recent = f.edge_nats_within(r, c, 0.05, (200.0, 91.0))
    assert whole == f.edge_nats(r, c, 0.05, 200.0) and recent == f.edge_nats(r, c, 0.05, 91.0)
    assert whole[0] > recent[0] > 3.0 and abs(whole[1]) < 0.5
