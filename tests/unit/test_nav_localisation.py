"""Particle filter, likelihood field and localiser on a synthetic map with ray-cast scans."""

import math
import time
from pathlib import Path

import numpy as np
import pytest

from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from erazem_geometry.transforms import normalize_angle
from navigation.cpu_meter import CpuMeter
from navigation.likelihood_field import LaserModelConfig, LikelihoodField, Scan
from navigation.localiser import (
    Localiser,
    LocaliserNodeConfig,
    UpdateConfig,
    checked_initial_pose,
    compose,
    inverse,
    saved_pose_record,
)
from navigation.particle_filter import (
    FilterConfig,
    ParticleFilter,
    kld_sample_limit,
    low_variance_resample,
    sample_motion_model_odometry,
)
from navigation.raycast import cast_ranges

RES = 0.05
FOV = math.radians(58.0)
BEAMS = 100
ANGLES = np.linspace(-FOV / 2, FOV / 2, BEAMS)
LASER = (0.05, 0.0, 0.0)  # laser pose in base_footprint


def asymmetric_room() -> OccupancyGrid:
    """An 8 x 6 m room with a dividing wall, a pillar and an alcove: no symmetry to confuse the filter."""
    data = np.zeros((120, 160), dtype=np.int8)
    data[:2, :] = data[-2:, :] = OCCUPIED
    data[:, :2] = data[:, -2:] = OCCUPIED
    data[:70, 80:82] = OCCUPIED  # wall from the bottom, gap above
    data[85:95, 30:40] = OCCUPIED  # pillar
    data[20:22, 110:150] = OCCUPIED  # shelf
    return OccupancyGrid(data, RES, origin_x=-4.0, origin_y=-3.0)


def scan_at(grid, pose, rng, noise=0.01):
    sensor = compose(pose, LASER)
    ranges = cast_ranges(grid, sensor, ANGLES, 8.0)
    ranges = ranges + noise * rng.standard_normal(BEAMS)
    ranges[ranges < 0.45] = np.nan
    return Scan(ranges, float(ANGLES[0]), float(ANGLES[1] - ANGLES[0]), 0.45, 8.0)


def test_motion_model_without_noise_is_exact_and_backwards_is_not_a_half_turn():
    rng = np.random.default_rng(0)
    particles = np.array([[1.0, 2.0, 0.5], [0.0, 0.0, -2.0]])
    odom_from, odom_to = (0.0, 0.0, 0.0), (1.0, 0.0, 0.3)
    moved = sample_motion_model_odometry(particles, odom_from, odom_to, (0, 0, 0, 0), rng)
    for before, after in zip(particles, moved):
        expected = compose(tuple(before), compose(inverse(odom_from), odom_to))
        assert after == pytest.approx(expected, abs=1e-9)
    many = np.zeros((5000, 3))
    backwards = sample_motion_model_odometry(many, (0, 0, 0), (-0.3, 0.0, 0.0), (0.2, 0.2, 0.2, 0.2), rng)
    assert np.mean(backwards[:, 0]) == pytest.approx(-0.3, abs=0.01)
    assert np.std(backwards[:, 2]) < 0.2, "reversing must not inject half-turn-sized heading noise"
    forwards = sample_motion_model_odometry(many, (0, 0, 0), (1.0, 0.0, 0.0), (0.2, 0.2, 0.2, 0.2), rng)
    assert np.std(forwards[:, 0]) == pytest.approx(math.sqrt(0.2), rel=0.1)


def test_low_variance_resampling_follows_the_weights():
    rng = np.random.default_rng(1)
    weights = np.array([0.1, 0.0, 0.6, 0.3])
    picks = low_variance_resample(weights, 1000, rng)
    counts = np.bincount(picks, minlength=4)
    assert counts[1] == 0
    assert counts / 1000 == pytest.approx(weights, abs=0.002)


def test_kld_particle_count_adapts_to_spread():
    limits = kld_sample_limit(np.array([2, 50, 500]), 0.05, 2.326)
    assert np.all(np.diff(limits) > 0)
    assert limits[1] == pytest.approx(750, abs=2)  # Fox (2003): ~ (k-1)/(2 eps) * (1 - a + sqrt(a) z)^3
    config = FilterConfig(min_particles=100, max_particles=5000)
    pf = ParticleFilter(config, np.random.default_rng(2))
    pf.initialise_gaussian(0.25, 0.25, math.radians(5), np.diag([1e-4, 1e-4, 1e-4]))  # one histogram bin
    pf.resample()
    assert len(pf.particles) == 100, "a tight cloud needs only min_particles"
    pf.initialise_gaussian(0.0, 0.0, 0.0, np.diag([4.0, 4.0, 3.0]))
    pf.resample()
    assert len(pf.particles) > 2000, "a wide cloud needs many more"


def test_estimate_uses_circular_mean_and_best_cluster():
    pf = ParticleFilter(FilterConfig(min_particles=10, max_particles=100), np.random.default_rng(3))
    pf.particles = np.array(
        [[1.0, 1.0, math.pi - 0.05]] * 60 + [[1.0, 1.0, -math.pi + 0.05]] * 30 + [[5.0, 5.0, 0.0]] * 10
    )
    pf.weights = np.full(100, 0.01)
    mean, cov = pf.estimate(cluster_radius=1.0)
    assert abs(normalize_angle(mean[2] - math.pi)) < 0.03
    assert mean[:2] == pytest.approx([1.0, 1.0])
    assert cov[2, 2] < 0.01


def test_likelihood_field_prefers_the_true_pose_and_is_fast():
    grid = asymmetric_room()
    rng = np.random.default_rng(4)
    truth = (-2.0, -1.0, 0.4)
    scan = scan_at(grid, truth, rng)
    field = LikelihoodField(grid, LaserModelConfig())
    candidates = np.array([truth, (-1.9, -1.0, 0.4), (-2.0, -1.0, 0.5), (1.0, 1.0, 2.0)])
    log_l, mean_beam, beams = field.log_likelihood(candidates, scan, LASER)
    assert beams == 60
    assert np.argmax(log_l) == 0
    assert mean_beam[0] > mean_beam[3]
    many = np.tile(np.array(truth), (2000, 1))
    durations = []
    for _ in range(3):  # the best of three: a CI neighbour's load is not this code's cost
        start = time.perf_counter()
        field.log_likelihood(many, scan, LASER)
        durations.append(time.perf_counter() - start)
    assert min(durations) < 0.1, durations


def room_with_a_thin_wall() -> OccupancyGrid:
    """A 2.5 cm map of a 6 x 6 m room whose inner wall, two cells (5 cm) thick, spans x 1.00-1.05."""
    data = np.zeros((240, 240), dtype=np.int8)
    data[:2, :] = data[-2:, :] = OCCUPIED
    data[:, :2] = data[:, -2:] = OCCUPIED
    data[40:200, 160:162] = OCCUPIED
    return OccupancyGrid(data, 0.025, origin_x=-3.0, origin_y=-3.0)


@pytest.mark.parametrize("penetration", [True, False])
def test_a_pose_pushed_through_a_thin_wall_fits_no_better_than_one_pulled_back(penetration):
    """Facing a 5 cm wall from 1 m: a pose 5 cm nearer puts the beam ends on the wall's far face.
    Scored by the distance to the nearest surface, that fits as well as the truth, which is what
    put the estimate ahead of the robot on thin walls; scored by how far the ends lie past the
    face the beams meet, it fits as badly as a pose 5 cm back."""
    grid = room_with_a_thin_wall()
    truth = (1.0 - 1.0 - LASER[0], 0.0, 0.0)  # the laser 1 m before the face at x = 1.00
    scan = scan_at(grid, truth, np.random.default_rng(3), noise=0.0)
    shifts = np.array([0.0, 0.025, 0.05, -0.025, -0.05])
    poses = np.column_stack([truth[0] + shifts, np.zeros(5), np.zeros(5)])
    field = LikelihoodField(grid, LaserModelConfig(score_penetration=penetration))
    log_l, _, _ = field.log_likelihood(poses, scan, LASER)
    at = dict(zip(shifts.tolist(), log_l - log_l[0], strict=True))
    assert max(at[-0.025], at[-0.05]) < -0.3, at
    if penetration:
        assert at[0.05] < -1.0 and at[0.05] <= 0.7 * at[-0.05], at
        assert at[0.025] <= 0.7 * at[-0.025], at
    else:  # the flaw: the far face fits
        assert at[0.05] > -0.2 and at[-0.05] < -1.0, at


def with_round_objects(grid: OccupancyGrid, objects) -> OccupancyGrid:
    """The grid with unmapped round objects (x, y, radius) drawn in: the world the scan sees."""
    rows, cols = np.indices(grid.data.shape)
    xs, ys = grid.cell_to_world(rows, cols)
    data = grid.data.copy()
    for x, y, radius in objects:
        data[np.hypot(xs - x, ys - y) <= radius] = OCCUPIED
    return OccupancyGrid(data, RES, origin_x=grid.origin_x, origin_y=grid.origin_y)


def room_with_unmapped_well() -> tuple[OccupancyGrid, OccupancyGrid, tuple[float, float]]:
    """(map, world, well): the asymmetric room, and the same room with a 0.12 m well 0.33 m off its south wall."""
    grid = asymmetric_room()
    well = (1.0, -2.45)
    return grid, with_round_objects(grid, [(*well, 0.12)]), well


@pytest.mark.parametrize("skip", [True, False])
def test_beams_on_an_unmapped_well_beside_a_wall_do_not_pull_the_estimate_to_the_wall(skip):
    """Facing a well along the wall behind it (a toss-a-coin approach), hits on the well's face
    look like hits on the wall 0.33 m nearer: scored, they pull the estimate ~5 cm towards the
    wall. Beam skipping leaves those beams out. Posterior mean of one scan over a 20 cm grid."""
    grid, world, well = room_with_unmapped_well()
    rng = np.random.default_rng(7)
    offsets = np.stack(np.meshgrid(np.linspace(-0.1, 0.1, 41), np.linspace(-0.1, 0.1, 41)), -1).reshape(-1, 2)
    field = LikelihoodField(grid, LaserModelConfig(beam_skip=skip))
    towards_wall = []
    for distance in (0.6, 0.8):
        truth = (well[0] + distance, well[1], math.pi)  # east of the well, looking west along the wall
        scan = scan_at(world, truth, rng)
        poses = np.column_stack(
            [truth[0] + offsets[:, 0], truth[1] + offsets[:, 1], np.full(len(offsets), math.pi)]
        )
        log_l, _, beams = field.log_likelihood(poses, scan, LASER)
        weights = np.exp(log_l - log_l.max())
        mean_y = float(np.sum(weights * poses[:, 1]) / weights.sum())
        towards_wall.append(truth[1] - mean_y)
    if skip:
        assert max(abs(b) for b in towards_wall) < 0.015, towards_wall
    else:  # the bias the skip removes (so this test can tell them apart)
        assert max(towards_wall) > 0.03, towards_wall


def drive(localiser, grid, start, controls, rng, odom_noise=0.02, odom=(0.0, 0.0, 0.0), with_odom=False):
    """Integrate (v, w, dt) controls; feed noisy odometry and ray-cast scans; return pose errors
    (and, `with_odom`, the odometry pose at the end, to go on from)."""
    truth = start
    errors = []
    for v, w, dt in controls:
        step = (v * dt, 0.0, w * dt)
        truth = compose(truth, step)
        noisy = (
            step[0] * (1 + odom_noise * rng.standard_normal()),
            0.0,
            step[2] * (1 + odom_noise * rng.standard_normal()),
        )
        odom = compose(odom, noisy)
        localiser.process_scan(odom, scan_at(grid, truth, rng), LASER)
        estimate = compose(localiser.map_to_odom(odom), odom)
        errors.append(
            (
                math.hypot(estimate[0] - truth[0], estimate[1] - truth[1]),
                abs(normalize_angle(estimate[2] - truth[2])),
            )
        )
    return (np.array(errors), odom) if with_odom else np.array(errors)


def square_loop(repeats=2):
    forward = [(0.3, 0.0, 0.1)] * 30
    turn = [(0.0, 1.0, 0.1)] * 16
    return (forward + turn) * 4 * repeats


def test_localiser_tracks_a_drive_within_centimetres():
    grid = asymmetric_room()
    rng = np.random.default_rng(5)
    localiser = Localiser(FilterConfig(), LaserModelConfig(), UpdateConfig(), rng)
    localiser.set_map(grid)
    start = (-3.0, -2.0, 0.0)
    localiser.set_pose(start, np.diag([0.01, 0.01, 0.003]))
    errors = drive(localiser, grid, start, square_loop(), rng)
    assert localiser.updates > 20
    assert errors[:, 0].max() < 0.1 and errors[:, 1].max() < math.radians(5)
    assert errors[:, 0].mean() < 0.05


def test_localiser_recovers_from_a_pose_one_metre_off():
    grid = asymmetric_room()
    rng = np.random.default_rng(6)
    localiser = Localiser(FilterConfig(), LaserModelConfig(), UpdateConfig(), rng)
    localiser.set_map(grid)
    start = (-3.0, -2.0, 0.0)
    localiser.set_pose((-2.2, -1.4, 0.0), np.diag([0.25, 0.25, 0.07]))
    errors = drive(localiser, grid, start, square_loop(), rng)
    assert errors[-60:, 0].max() < 0.1, f"not converged: last errors {errors[-5:, 0]}"
    assert errors[-60:, 1].max() < math.radians(5)


def test_a_step_publishes_the_estimate_only_after_an_update_and_meters_only_updates():
    grid = asymmetric_room()
    rng = np.random.default_rng(8)
    localiser = Localiser(FilterConfig(), LaserModelConfig(), UpdateConfig(), rng)
    localiser.set_map(grid)
    start = (-3.0, -2.0, 0.0)
    localiser.set_pose(start, np.diag([0.01, 0.01, 0.003]))
    meter = CpuMeter()
    first = localiser.step((0.0, 0.0, 0.0), scan_at(grid, start, rng), LASER, 0.0, meter)
    assert first.updated and first.estimate is not None and meter.count == 1
    pose, cov, particles = first.estimate
    assert math.hypot(pose[0] - start[0], pose[1] - start[1]) < 0.05
    assert cov.shape == (3, 3) and particles.shape[1] == 3
    assert first.map_to_odom == pytest.approx(compose(pose, inverse((0.0, 0.0, 0.0))))
    standing = localiser.step((0.01, 0.0, 0.0), scan_at(grid, start, rng), LASER, 0.1, meter)
    assert not standing.updated and standing.estimate is None and standing.lost == []
    assert standing.map_to_odom == pytest.approx(first.map_to_odom), "between updates map -> odom stands"
    assert meter.count == 1


def test_a_localiser_starts_from_its_launchs_saved_map_to_odom_else_from_the_initial_pose():
    config = LocaliserNodeConfig(initial_pose_x=1.0, initial_pose_y=2.0, initial_pose_a=0.5)
    fresh = Localiser(FilterConfig(), LaserModelConfig(), UpdateConfig(), np.random.default_rng(1))
    assert fresh.start(config, None, "run-1") is None
    assert fresh.pose_at_update == (1.0, 2.0, 0.5)
    saved = saved_pose_record((0.3, -0.2, 0.1), np.diag([0.01, 0.01, 0.01]), "run-1")
    respawned = Localiser(FilterConfig(), LaserModelConfig(), UpdateConfig(), np.random.default_rng(1))
    note = respawned.start(config, saved, "run-1")
    assert "resuming from the saved map -> odom (0.30, -0.20, 0.10)" in note
    assert respawned.resume_anchor is not None and respawned.pose_at_update is None
    other = Localiser(FilterConfig(), LaserModelConfig(), UpdateConfig(), np.random.default_rng(1))
    assert other.start(config, saved, "run-2") is None, "another launch's record is not taken"


def test_an_initial_pose_is_checked_and_an_all_zero_covariance_takes_the_default():
    default = np.diag([0.01, 0.01, 0.0076])
    pose, cov = checked_initial_pose("/map", "map", (1.0, 2.0, 0.5), np.zeros((3, 3)), default)
    assert pose == (1.0, 2.0, 0.5) and np.allclose(cov, default)
    _, given = checked_initial_pose("", "map", (1.0, 2.0, 0.5), np.eye(3) * 0.2, default)
    assert np.allclose(given, np.eye(3) * 0.2)
    with pytest.raises(ValueError, match="frame 'odom', expected 'map'"):
        checked_initial_pose("odom", "map", (1.0, 2.0, 0.5), default, default)
    with pytest.raises(ValueError, match="not finite"):
        checked_initial_pose("map", "map", (math.nan, 2.0, 0.5), default, default)


def test_bad_inputs_are_named():
    with pytest.raises(ValueError, match="min_particles"):
        FilterConfig(min_particles=10, max_particles=5)
    pf = ParticleFilter(FilterConfig(min_particles=10, max_particles=20))
    with pytest.raises(ValueError, match="covariance"):
        pf.initialise_gaussian(0, 0, 0, np.eye(2))
    pf.initialise_gaussian(0, 0, 0, np.eye(3))
    with pytest.raises(ValueError, match="log-likelihoods"):
        pf.weigh(np.zeros(3))


def test_augmented_mcl_injects_random_particles_when_likelihood_drops():
    drawn = []

    def sampler(n):
        drawn.append(n)
        return np.tile([9.0, 9.0, 0.0], (n, 1))

    config = FilterConfig(
        min_particles=100, max_particles=200, recovery_alpha_slow=0.01, recovery_alpha_fast=0.5
    )
    pf = ParticleFilter(config, np.random.default_rng(7), uniform_sampler=sampler)
    pf.initialise_gaussian(0.0, 0.0, 0.0, np.diag([1e-4, 1e-4, 1e-4]))
    for _ in range(5):
        pf.weigh(np.zeros(len(pf.particles)), np.full(len(pf.particles), 0.5))
        pf.resample()
    assert not drawn and pf.random_fraction() == 0.0
    pf.weigh(np.zeros(len(pf.particles)), np.full(len(pf.particles), 0.05))  # the scan stops fitting
    assert pf.random_fraction() > 0.3
    pf.resample()
    assert drawn and np.sum(pf.particles[:, 0] == 9.0) == drawn[0]
    off = ParticleFilter(FilterConfig(), np.random.default_rng(7), uniform_sampler=sampler)
    off.initialise_gaussian(0.0, 0.0, 0.0, np.eye(3))
    off.weigh(np.zeros(len(off.particles)), np.full(len(off.particles), 0.5))
    off.weigh(np.zeros(len(off.particles)), np.full(len(off.particles), 0.01))
    assert off.random_fraction() == 0.0, "off by default, as in the TurtleBot configuration"


def test_a_respawned_localiser_resumes_only_its_own_launchs_saved_map_to_odom():
    from navigation.localiser import saved_map_to_odom, saved_pose_record

    record = saved_pose_record((1.0, -2.0, 0.5), np.diag([1e-4, 4e-4, 1e-4]), "run-7")
    anchor, cov = saved_map_to_odom(record, "run-7")
    assert anchor == (1.0, -2.0, 0.5)
    np.testing.assert_allclose(np.diag(cov), [0.0009, 0.0009, 0.0009])  # at least 3 cm / 0.03 rad
    assert saved_map_to_odom(record, "run-8") is None, "a master that outlived its launch"
    assert saved_map_to_odom(None, "run-7") is None
    assert saved_map_to_odom({**record, "map_to_odom": [1.0, "nan", 0.0]}, "run-7") is None
    assert saved_map_to_odom({**record, "cov": [1.0]}, "run-7") is None
    assert saved_map_to_odom({"run_id": "run-7"}, "run-7") is None


def test_a_resumed_filter_puts_the_robot_where_odometry_took_it_since_the_save():
    """Killed at the start, respawned after the robot drove 1 m on: the saved map -> odom and
    the odometry of the first scan give the new pose."""
    grid = asymmetric_room()
    rng = np.random.default_rng(8)
    localiser = Localiser(FilterConfig(), LaserModelConfig(), UpdateConfig(), rng)
    localiser.set_map(grid)
    localiser.resume((-3.0, -2.0, 0.0), np.diag([0.0009, 0.0009, 0.0009]))  # odom began at (-3, -2, 0)
    truth, odom = (-2.0, -2.0, 0.0), (1.0, 0.0, 0.0)
    localiser.process_scan(odom, scan_at(grid, truth, rng), LASER)
    estimate = compose(localiser.map_to_odom(odom), odom)
    assert math.hypot(estimate[0] - truth[0], estimate[1] - truth[1]) < 0.02
    assert localiser.ready and localiser.resume_anchor is None


def thin_walled_world():
    """A 4.5 x 3.5 m box of 5.4 cm walls whose faces fall inside 5 cm cells, a slanted inner wall
    and a pillar: what a 5 cm map cannot draw to better than a couple of centimetres."""
    from erazem_world.world import Pose2D, Wall, World

    t = 0.054
    walls = [
        Wall(0.013, 1.763, 0.0, 4.5, t, 0.6),
        Wall(0.013, -1.737, 0.0, 4.5, t, 0.6),
        Wall(-2.237, 0.013, math.pi / 2, 3.5 + t, t, 0.6),
        Wall(2.263, 0.013, math.pi / 2, 3.5 + t, t, 0.6),
        Wall(0.61, 0.72, math.radians(33.0), 1.2, t, 0.6),
        Wall(-1.1, -0.9, 0.2, 0.3, 0.3, 0.6),
    ]
    return World("thin", Path("thin.yaml"), Pose2D(-1.5, 0.4, 0.0), walls=walls)


def test_thin_walls_drawn_a_centimetre_off_still_localise_within_centimetres():
    """Scans cast on the true walls (a 1 cm raster), the localiser on the map it is given. Here
    every face of the box lies about 1 cm off on both maps (2.5 cm: all four walls too fat).
    Scoring the beam ends that pass through a wall's middle by their distance to its far face
    left the 5 cm map 3 cm off; scored by how far they lie past the face they meet, both maps
    stay within about 2 cm."""
    from erazem_world.maps import world_occupancy

    world = thin_walled_world()
    truth = world_occupancy(world, 0.01)
    start = (-1.5, 0.4, 0.0)
    forward, turn = [(0.25, 0.0, 0.1)] * 24, [(0.0, 1.0, 0.1)] * 16
    mean_error = {}
    for penetration, resolution in ((True, 0.05), (True, 0.025), (False, 0.05)):
        settled = []
        for seed in (7, 8):
            rng = np.random.default_rng(seed)
            laser = LaserModelConfig(score_penetration=penetration)
            localiser = Localiser(FilterConfig(), laser, UpdateConfig(), rng)
            localiser.set_map(world_occupancy(world, resolution))
            localiser.set_pose(start, np.diag([0.01, 0.01, 0.003]))
            errors = drive(localiser, truth, start, (forward + turn) * 5, rng, odom_noise=0.01)
            settled.append(errors[len(errors) // 4 :, 0].mean())
        mean_error[(penetration, resolution)] = float(np.mean(settled))
    assert mean_error[(True, 0.05)] < 0.02, mean_error
    assert mean_error[(True, 0.025)] < 0.03, mean_error
    assert mean_error[(False, 0.05)] > 1.5 * mean_error[(True, 0.05)], mean_error


def late_scan_drive(localiser, grid, start, controls, rng, late_steps=1, dt=0.1):
    """Controls (v, w) every dt; each scan is taken `late_steps` steps before the odometry (and the
    stamp) it is paired with, as a depth image stamped after its capture. The end pose error."""
    truths, odom, stamp = [start], (0.0, 0.0, 0.0), 0.0
    for v, w in controls:
        step = (v * dt, 0.0, w * dt)
        truths.append(compose(truths[-1], step))
        odom, stamp = compose(odom, step), stamp + dt
        captured = truths[max(len(truths) - 1 - late_steps, 0)]
        localiser.process_scan(odom, scan_at(grid, captured, rng), LASER, stamp)
    estimate = compose(localiser.map_to_odom(odom), odom)
    truth = truths[-1]
    return math.hypot(estimate[0] - truth[0], estimate[1] - truth[1]), abs(
        normalize_angle(estimate[2] - truth[2])
    )


@pytest.mark.parametrize("gate", [0.0, 0.3])
def test_scans_stamped_late_in_fast_turns_do_not_turn_a_sure_estimate(gate):
    """Depth 100 ms late, four quarter turns at 1 rad/s with stops: weighing those scans left the
    yaw degrees off where the robot then stood; a sure filter only moves its particles through a
    fast turn and weighs the first scan after it."""
    grid = asymmetric_room()
    rng = np.random.default_rng(12)
    localiser = Localiser(FilterConfig(), LaserModelConfig(), UpdateConfig(measure_max_turn_rate=gate), rng)
    localiser.set_map(grid)
    start = (-1.0, -1.0, 0.0)
    localiser.set_pose(start, np.diag([1e-4, 1e-4, 1e-4]))
    quarter = [(0.0, 1.0)] * 16 + [(0.0, 0.0)] * 10
    _, yaw = late_scan_drive(localiser, grid, start, quarter * 4, rng)
    if gate:
        assert math.degrees(yaw) < 1.0, f"yaw {math.degrees(yaw):.2f} deg off after the turns"
    else:
        assert math.degrees(yaw) > 3.0, (
            "the late scans no longer turn an ungated filter: the test shows nothing"
        )
