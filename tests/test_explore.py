"""Driving through unknown obstacles (thesis §6.4) and footprint collisions against the truth."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim.config import load_config
from factory_sim.config.lidar import LidarConfig
from factory_sim.config.scenario import ObstacleConfig
from factory_sim.config.shipped import load_amr, load_scenario
from factory_sim.missions.explore import _nearest_free, drive_unknown
from factory_sim.world import dilate, scenario_space, space_from_boxes
from factory_sim.world.footprint import FootprintChecker

ROOT = Path(__file__).resolve().parents[1]
AMR = load_amr()
LIDAR = load_config(LidarConfig, ROOT / "robots" / "hokuyo_urg04lx.yaml")
AVOID = ("thesis_avoid_1.yaml", "thesis_avoid_2.yaml", "thesis_avoid_3.yaml")


@pytest.fixture(scope="module", params=AVOID)
def avoid_run(request):
    scenario, _ = load_scenario(request.param)
    return scenario, drive_unknown(scenario, AMR, LIDAR, rng=np.random.default_rng(1))


def test_reaches_goal_without_collisions(avoid_run):
    """Each §6.4 scenario: the goal is reached within 0.1 m and the real body touches nothing."""
    scenario, result = avoid_run
    assert result.reached
    assert math.dist(result.true_poses[-1, :2], scenario.goal) <= 0.1
    assert result.collisions == 0


def test_unknown_obstacles_force_replans(avoid_run):
    """The obstacles are unseen at the start, so the first plan is blocked and replanned."""
    _, result = avoid_run
    assert result.replans >= 1
    assert len(result.paths) >= result.replans + 1
    assert result.occupied.any()


def test_final_map_is_the_dilated_hits(avoid_run):
    """The map planned on is the mapped obstacles dilated by the robot's half-diagonal."""
    _, result = avoid_run
    radius = math.hypot(AMR.width_m, AMR.length_m) / 2
    expected = dilate(result.occupied, radius, result.frame, outside_blocked=True)
    assert np.array_equal(result.grid, expected)


def test_stays_on_the_floor(avoid_run):
    """No true pose ever leaves the floor's bounds."""
    scenario, result = avoid_run
    (x0, y0), (x1, y1) = scenario.bounds_min, scenario.bounds_max
    xy = result.true_poses[:, :2]
    assert (xy[:, 0] > x0).all() and (xy[:, 0] < x1).all()
    assert (xy[:, 1] > y0).all() and (xy[:, 1] < y1).all()


def test_path_length_is_the_true_distance(avoid_run):
    """path_length_m is the summed true motion, at least the straight start-goal distance."""
    scenario, result = avoid_run
    steps = np.hypot(*np.diff(result.true_poses[:, :2], axis=0).T).sum()
    assert result.path_length_m == pytest.approx(steps)
    assert result.path_length_m > math.dist(scenario.start, scenario.goal)


def test_goal_in_closed_box_stops_at_nearest_point():
    """A goal walled in on all sides: the robot stops outside the box, short of the goal."""
    base, _ = load_scenario("thesis_avoid_1.yaml")
    walls = {"box_s": ((4.1, 4.1), (5.9, 4.2)), "box_n": ((4.1, 5.8), (5.9, 5.9)),
             "box_w": ((4.1, 4.1), (4.2, 5.9)), "box_e": ((5.8, 4.1), (5.9, 5.9))}
    box = tuple(ObstacleConfig(name=n, kind="box", min=lo, max=hi) for n, (lo, hi) in walls.items())
    scenario = dataclasses.replace(base, obstacles=box, start=(1.0, 1.0))
    result = drive_unknown(scenario, AMR, LIDAR, rng=np.random.default_rng(2), max_time_s=120.0)
    end = result.true_poses[-1, :2]
    assert not result.reached
    assert result.time_s < 120.0                    # it stopped, not ran out of time
    assert result.collisions == 0
    assert not (4.1 < end[0] < 5.9 and 4.1 < end[1] < 5.9)
    assert math.dist(end, (5.0, 5.0)) < 1.5          # next to the box, not anywhere
    assert math.dist(end, result.paths[-1][-1]) < 0.1


@pytest.mark.parametrize("theta", [0.0, math.pi / 2, math.pi, -math.pi / 2])
def test_footprint_hits_wall_only_when_overlapping(theta):
    """The real rectangle at any right-angle heading: overlapping a wall hits, 1 cm clear not."""
    checker = FootprintChecker(space_from_boxes([_Box((1.0, -1.0), (2.0, 1.0))]), AMR)
    reach = (AMR.length_m if abs(math.cos(theta)) > 0.5 else AMR.width_m) / 2
    x = 1.0 - reach
    assert checker.hits((x + 0.005, 0.0, theta))
    assert not checker.hits((x - 0.01, 0.0, theta))


def test_footprint_diagonal_heading_reaches_further():
    """At 45 degrees the corner sticks out beyond both half-sizes: it hits where 0 degrees does
    not."""
    checker = FootprintChecker(space_from_boxes([_Box((1.0, -1.0), (2.0, 1.0))]), AMR)
    corner = (AMR.length_m + AMR.width_m) / 2 * math.sqrt(0.5)
    x = 1.0 - corner
    assert checker.hits((x + 0.005, 0.0, math.pi / 4))
    assert not checker.hits((x - 0.01, 0.0, math.pi / 4))
    assert not checker.hits((x + 0.005, 0.0, 0.0))


def test_collision_episodes_count_entering_contact():
    """Contact lasting several steps is one collision; leaving and re-entering is another."""
    checker = FootprintChecker(space_from_boxes([_Box((1.0, -1.0), (2.0, 1.0))]), AMR)
    clear, touching = (0.5, 0.0, 0.0), (0.9, 0.0, 0.0)
    assert not checker.start(clear)
    for pose in (clear, touching, touching, touching, clear, touching):
        checker.step(pose)
    assert checker.collisions == 2


def test_starting_in_contact_is_not_a_collision():
    """The thesis starts overlap the floor's fence at 45 degrees; that is reported, not counted."""
    scenario, _ = load_scenario("thesis_avoid_1.yaml")
    checker = FootprintChecker(scenario_space(scenario), AMR)
    assert checker.start((0.2, 0.2, math.pi / 4))
    checker.step((0.2, 0.2, math.pi / 4))
    assert checker.collisions == 0


def test_same_seed_same_run():
    """Two runs from the same seed agree exactly; another seed changes the noise."""
    scenario, _ = load_scenario("thesis_avoid_2.yaml")
    a, b, c = (drive_unknown(scenario, AMR, LIDAR, rng=np.random.default_rng(s))
               for s in (7, 7, 8))
    assert np.array_equal(a.true_poses, b.true_poses)
    assert np.array_equal(a.grid, b.grid)
    assert (a.replans, a.collisions, a.time_s) == (b.replans, b.collisions, b.time_s)
    assert len(a.paths) == len(b.paths)
    assert all(np.array_equal(p, q) for p, q in zip(a.paths, b.paths, strict=True))
    assert not np.array_equal(a.true_poses, c.true_poses)


@dataclasses.dataclass(frozen=True)
class _Box:
    min: tuple[float, float]
    max: tuple[float, float]


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), fill=st.floats(0.0, 0.995))
def test_nearest_free_cell_is_the_nearest_with_the_lowest_row_and_column(seed, fill):
    """The windowed search agrees with a brute-force scan of the whole grid."""
    rng = np.random.default_rng(seed)
    shape = tuple(int(v) for v in rng.integers(1, 40, size=2))
    grid = rng.random(shape) < fill
    grid.flat[int(rng.integers(grid.size))] = False        # at least one free cell
    cell = (int(rng.integers(-3, shape[0] + 3)), int(rng.integers(-3, shape[1] + 3)))
    r = min(max(cell[0], 0), shape[0] - 1)
    c = min(max(cell[1], 0), shape[1] - 1)
    free = [(i, j) for i in range(shape[0]) for j in range(shape[1]) if not grid[i, j]]
    expected = min(free, key=lambda f: ((f[0] - r) ** 2 + (f[1] - c) ** 2, f))
    assert _nearest_free(grid, cell) == expected
