"""UWB ranging and the localization estimators: known solutions, filter consistency, the NLOS
model and the bad input a user can write."""

import json
import math

import numpy as np
import pytest
import simpy
import yaml
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.stats import chi2

from factory_sim.config import ConfigError
from factory_sim.config.amr import OdometryErrors
from factory_sim.config.scenario import ObstacleConfig, ScenarioConfig
from factory_sim.config.shipped import load_scenario, load_uwb, shipped_path
from factory_sim.config.uwb import EkfConfig, UwbConfig
from factory_sim.robot.body import AmrBody
from factory_sim.robot.localization import ESTIMATORS, RangeEkf, multilaterate
from factory_sim.robot.loop import ControlLoop
from factory_sim.robot.uwb import Range, UwbRanger
from factory_sim.world.raycast import segments_of

ANCHORS = ((0.2, 0.2), (7.8, 0.2), (7.8, 5.8), (0.2, 5.8))
SEEDS = 20


def _ekf_loop(amr, seed, *, wheels=None, uwb=None, errors=None, steps=250,
              start=(2.0, 2.0, 0.3), anchors=ANCHORS, segments=None):
    """A loop driving constant `wheels` (None: standing) on an EKF; the EKF's start estimate is
    drawn from its own initial covariance, so its first error is one it believes in."""
    uwb = uwb or UwbConfig()
    enc_rng, range_rng, init_rng = np.random.default_rng(seed).spawn(3)
    body = AmrBody(None, amr, start, enc_rng, errors=errors)
    ekf = RangeEkf(uwb)
    env = simpy.Environment()
    loop = ControlLoop(env, body, localization=ekf, segments=segments,
                       ranger=UwbRanger(uwb, anchors, range_rng), max_steps=steps)
    ekf.x = ekf.x + init_rng.multivariate_normal(np.zeros(3), ekf.P)
    loop.driver = lambda _loop: wheels
    return env, loop, ekf


def _pose_error(loop) -> np.ndarray:
    e = np.array(loop.believed) - np.array(loop.pose)
    e[2] = math.remainder(e[2], math.tau)
    return e


def test_the_registry_offers_the_four_estimators_by_name():
    assert set(ESTIMATORS.names()) >= {"truth", "odometry", "uwb", "ekf"}
    with pytest.raises(ConfigError, match="did you mean 'ekf'"):
        ESTIMATORS.get("ekg")


def test_a_ranging_estimator_needs_a_ranger(amr):
    body = AmrBody(None, amr, (1.0, 1.0, 0.0), np.random.default_rng(0))
    with pytest.raises(ValueError, match="needs UWB ranging"):
        ControlLoop(simpy.Environment(), body, localization="ekf")


def test_a_standing_robots_covariance_converges_to_the_information_of_its_ranges(amr):
    """Standing, the prediction adds nothing, so the position covariance can only shrink, and
    it must reach the inverse of the prior's information plus every range's H^T H / sigma^2."""
    uwb = UwbConfig(ekf=EkfConfig(initial_sigma_m=0.5, gate_chi2=None))
    for seed in range(5):
        env, loop, ekf = _ekf_loop(amr, seed, uwb=uwb, steps=250)
        first = np.linalg.norm(_pose_error(loop)[:2])
        traces = []
        loop.on_step.append(lambda _loop, t=traces, f=ekf: t.append(np.trace(f.P[:2, :2])))
        env.run(loop.start())
        assert np.all(np.diff(traces) <= 1e-15)
        truth = np.array(loop.pose[:2])
        info = np.linalg.inv(np.diag([0.25, 0.25]))
        for k in range(ekf.accepted):
            u = truth - np.array(ANCHORS[k % 4])
            u /= np.linalg.norm(u)
            info += np.outer(u, u) / 0.1 ** 2
        expected = np.linalg.inv(info)
        assert ekf.P[:2, :2] == pytest.approx(expected, rel=0.05, abs=1e-7)
        last = np.linalg.norm(_pose_error(loop)[:2])
        assert last < 5 * math.sqrt(np.trace(expected))
        assert last < first or first < 0.05


def _mean_nees(amr, wheels, uwb, seeds=SEEDS):
    """The NEES at every period's end, averaged over the seeds (the ANEES)."""
    runs = []
    for seed in range(seeds):
        env, loop, ekf = _ekf_loop(amr, seed, wheels=wheels, uwb=uwb,
                                   errors=OdometryErrors(1.0, 1.0, 0.002))
        out = []
        loop.on_step.append(lambda lp, out=out, ekf=ekf: out.append(
            _pose_error(lp) @ np.linalg.solve(ekf.P, _pose_error(lp))))
        env.run(loop.start())
        runs.append(out)
    return np.mean(runs, axis=0)


@pytest.mark.parametrize("wheels", [(0.25, 0.25), (0.2, 0.3)], ids=["straight", "turning"])
def test_the_filters_nees_stays_within_its_chi_square_bounds(amr, wheels):
    """With the robot's slip the filter's own model (no diameter error), the errors are as
    large as the covariance says: the NEES averaged over the seeds lies within the two-sided
    95 % bounds of chi-square(3 x seeds) / seeds, over the run and nearly everywhere in it."""
    model = UwbConfig(ekf=EkfConfig(wheel_noise_m_per_sqrt_m=0.002, wheel_scale_std=0.0))
    lo, hi = chi2.ppf([0.025, 0.975], 3 * SEEDS) / SEEDS
    anees = _mean_nees(amr, wheels, model)
    assert lo < anees.mean() < hi
    assert np.mean((anees > lo) & (anees < hi)) >= 0.85
    # a filter that believes its ranges five times better than they are is caught
    overconfident = UwbConfig(ekf=EkfConfig(wheel_noise_m_per_sqrt_m=0.002, wheel_scale_std=0.0,
                                            range_sigma_m=0.02))
    assert _mean_nees(amr, wheels, overconfident, seeds=5).mean() > hi


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-20, 20), st.floats(-20, 20)), min_size=3, max_size=8),
       st.tuples(st.floats(-20, 20), st.floats(-20, 20)))
def test_multilateration_recovers_a_position_from_exact_ranges(anchors, xy):
    a = np.array(anchors)
    spread = np.linalg.svd(a - a.mean(axis=0), compute_uv=False)
    assume(spread[-1] >= 1.0)   # anchors (nearly) on one line fix no position across it
    got = multilaterate(a, np.hypot(*(a - np.array(xy)).T))
    assert got == pytest.approx(xy, abs=1e-6)


def test_multilateration_refuses_anchors_on_a_line():
    a = np.array([(0.0, 0.0), (1.0, 1.0), (3.0, 3.0)])
    assert multilaterate(a, np.hypot(*(a - (1.0, 2.0)).T)) is None


def test_the_gate_refuses_a_planted_1_m_outlier_and_no_gate_takes_it(amr):
    for gate in (9.0, None):
        uwb = UwbConfig(ekf=EkfConfig(gate_chi2=gate, nlos_innovation_limit=None))
        env, loop, ekf = _ekf_loop(amr, 1, uwb=uwb, steps=100)
        env.run(loop.start())
        x, P, rejected = ekf.x.copy(), ekf.P.copy(), ekf.rejected
        predicted = math.dist(x[:2], ANCHORS[0])
        ekf.update((0.0, 0.0), [Range(loop.t_s, 0, ANCHORS[0], predicted + 1.0, True)],
                   loop.t_s, loop.t_s + loop.dt)
        if gate is None:   # taken whole: the state moves by the Kalman gain times 1 m
            H = np.array([*(x[:2] - ANCHORS[0]) / predicted, 0.0])
            gain = P @ H / (H @ P @ H + 0.1 ** 2)
            assert ekf.x == pytest.approx(x + gain, abs=1e-12)
        else:
            assert ekf.rejected == rejected + 1
            assert np.array_equal(ekf.x, x) and np.array_equal(ekf.P, P)


def _blocked_floor():
    """An 8 x 6 m floor with a machine between (4, 1) and the anchor at (7.8, 5.8)."""
    return ScenarioConfig(name="blocked", bounds_min=(0.0, 0.0), bounds_max=(8.0, 6.0),
                          start=(1.0, 1.0), uwb_anchors=ANCHORS,
                          obstacles=(ObstacleConfig("machine", min=(5.0, 2.5), max=(6.0, 3.5)),))


def test_a_range_through_an_obstacle_is_late_by_the_nlos_bias():
    scenario = _blocked_floor()
    segments = segments_of(scenario)
    exact = UwbConfig(sigma_m=0.0, nlos_sigma_m=0.0, nlos_bias_m=0.3)
    ranger = UwbRanger(exact, scenario.anchors(), np.random.default_rng(0))
    here = (4.0, 1.0)
    got = [ranger.measure(here, 0.0, segments) for _ in range(4)]
    assert [r.nlos for r in got] == [False, False, True, False]
    for r in got:
        true = math.dist(here, r.anchor_xy)
        assert r.range_m == pytest.approx(true + (0.3 if r.nlos else 0.0), abs=1e-12)
    noisy = UwbConfig(sigma_m=0.1, nlos_sigma_m=0.2, nlos_bias_m=0.3)
    ranger = UwbRanger(noisy, scenario.anchors(), np.random.default_rng(1))
    errors = {False: [], True: []}
    for _ in range(4000):
        r = ranger.measure(here, 0.0, segments)
        errors[r.nlos].append(r.range_m - math.dist(here, r.anchor_xy))
    for nlos, (bias, sigma) in {False: (0.0, 0.1), True: (0.3, 0.2)}.items():
        e = np.array(errors[nlos])
        assert e.mean() == pytest.approx(bias, abs=4 * sigma / math.sqrt(len(e)))
        assert e.std() == pytest.approx(sigma, rel=0.1)


def test_an_anchor_behind_a_machine_is_found_out_and_its_ranges_refused(amr):
    """Standing with one anchor's line of sight blocked, its ranges run long by about the gate's
    width: the gate alone lets many through, the anchor's innovation mean refuses them, and the
    estimate stays closer to the truth than with either test off."""
    scenario = _blocked_floor()
    errors = {}
    for label, gate, limit in (("both", 9.0, 1.5), ("gate", 9.0, None), ("none", None, None)):
        uwb = UwbConfig(ekf=EkfConfig(gate_chi2=gate, nlos_innovation_limit=limit))
        errs = []
        for seed in range(6):
            env, loop, ekf = _ekf_loop(amr, seed, uwb=uwb, steps=250, start=(4.0, 1.0, 0.0),
                                       segments=segments_of(scenario))
            env.run(loop.start())
            errs.append(np.linalg.norm(_pose_error(loop)[:2]))
            if label == "both":
                assert ekf.innovation_mean[2] > 1.5 > max(ekf.innovation_mean[i] for i in (0, 1, 3))
        errors[label] = np.mean(errs)
    assert errors["both"] < 0.5 * errors["gate"] and errors["gate"] < errors["none"]
    assert errors["both"] < 0.03


def test_ranges_arrive_round_robin_at_the_shared_rate_as_events_on_the_clock(amr):
    for dropout in (0.0, 0.5):
        uwb = UwbConfig(dropout=dropout)
        env, loop, _ekf = _ekf_loop(amr, 2, uwb=uwb, steps=250)   # 10 s
        seen = []
        original = loop.estimator.update

        def spy(increment, ranges, t0, t1, original=original, seen=seen):
            assert all(t0 - 1e-9 <= r.t_s <= t1 + 1e-9 for r in ranges)
            seen.extend(ranges)
            return original(increment, ranges, t0, t1)

        loop.estimator.update = spy
        env.run(loop.start())
        times = np.array([r.t_s for r in seen])
        slots = np.round(times * uwb.rate_hz)
        assert np.allclose(times * uwb.rate_hz, slots)
        assert [r.anchor for r in seen] == [int(k) % 4 for k in slots]
        expected = 10.0 * uwb.rate_hz * (1 - dropout)
        assert abs(len(seen) - expected) < 4 * math.sqrt(expected * max(dropout, 0.01)) + 2


def _scenario_file(tmp_path, **changes):
    tree = yaml.safe_load(shipped_path("layouts", "open_floor.yaml").read_text())
    path = tmp_path / "floor.yaml"
    path.write_text(yaml.safe_dump({**tree, **changes}))
    return path


@pytest.mark.parametrize(("anchors", "needle"), [
    ([[1, 1], [2, 2]], "fewer than MIN_UWB_ANCHORS = 3"),
    ([[1, 1], [2, 2], [4, 4], [5, 5]], "lie on one line"),
    ([[1, 1], [2, 2], [3, 1], [9, 1]], "uwb_anchors[3]: (9.00, 1.00) is off the floor"),
    ([[1, 1], [2, 2], [3, -0.5]], "uwb_anchors[2]: (3.00, -0.50) is off the floor"),
])
def test_bad_anchors_are_one_line_naming_the_file_and_field(tmp_path, anchors, needle):
    path = _scenario_file(tmp_path, uwb_anchors=anchors)
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    text = str(err.value)
    assert "\n" not in text and str(path) in text and "uwb_anchors" in text and needle in text


@pytest.mark.parametrize("key", ["sigma_m", "nlos_sigma_m", "nlos_bias_m",
                                 "ekf.wheel_noise_m_per_sqrt_m"])
def test_a_negative_noise_is_one_line_naming_the_file_and_field(tmp_path, key):
    tree = yaml.safe_load(shipped_path("robots", "pozyx_uwb.yaml").read_text())
    node = tree
    *parents, leaf = key.split(".")
    for p in parents:
        node = node[p]
    node[leaf] = -0.1
    path = tmp_path / "uwb.yaml"
    path.write_text(yaml.safe_dump(tree))
    with pytest.raises(ConfigError) as err:
        load_uwb(path)
    text = str(err.value)
    assert "\n" not in text and str(path) in text and f"{key}: must be >= 0.0" in text


def test_the_cli_refuses_bad_anchors_with_exit_2(cli, tmp_path):
    path = _scenario_file(tmp_path, uwb_anchors=[[1, 1], [2, 2]])
    p = cli("route", "--layout", str(path), "--localization", "ekf")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and str(path) in p.stderr


def test_a_scenario_without_anchors_has_four_at_its_corners_inset():
    scenario, _ = load_scenario("open_floor.yaml")
    assert scenario.anchors() == ((0.2, 0.2), (7.8, 0.2), (7.8, 5.8), (0.2, 5.8))


def test_the_ekf_keeps_the_working_route_better_than_odometry_or_uwb_alone(cli):
    """The default working route, as `factory-sim route` drives it: the fused estimate is
    closer to the truth than either of its sources, in position and heading."""
    rmse = {}
    for name in ("odometry", "uwb", "ekf"):
        p = cli("route", "--localization", name, "--json")
        assert p.returncode == 0
        rmse[name] = json.loads(p.stdout)["localization_rmse"]
    for key in ("position_m", "heading_deg"):
        assert rmse["ekf"][key] < min(rmse["odometry"][key], rmse["uwb"][key])


def test_truth_and_odometry_are_the_bodys_own_poses(amr):
    """The two estimators without UWB read the body: the drive steered by each is the one the
    loop drove before estimators existed (its pose arrays are those poses)."""
    from factory_sim.robot import drive_points
    points = [(3.0, 1.0), (4.0, 2.5), (2.0, 3.0)]
    for name in ("truth", "odometry"):
        old = drive_points(amr, (1.0, 1.0, 0.0), points, rng=np.random.default_rng(3),
                           use_odometry=name == "odometry")
        new = drive_points(amr, (1.0, 1.0, 0.0), points, rng=np.random.default_rng(3),
                           localization=name)
        assert np.array_equal(old.true_poses, new.true_poses)
        own = new.true_poses if name == "truth" else new.odometry_poses
        assert np.array_equal(new.believed_poses, own)


def test_a_believed_pose_off_the_floor_is_planned_from_the_floors_edge():
    """A noisy fix can put the robot's belief outside the floor; its plan starts at the nearest
    cell on the grid, and the path ahead can be checked (it once indexed past the grid)."""
    from factory_sim.missions.explore import _plan_route
    from factory_sim.world import scenario_grid
    scenario, _ = load_scenario("open_floor.yaml")
    frame, _raw, grid = scenario_grid(scenario, 0.22)
    route = _plan_route("astar", frame, grid, (-0.4, 3.0), (6.0, 3.0), {})
    assert route.found and all(frame.contains(tuple(c)) for c in route.cells)
    assert isinstance(route.blocked_ahead(grid, 0), bool)


def test_the_uwb_defaults_are_the_shipped_file():
    assert UwbConfig() == load_uwb()


def test_a_uwb_file_without_a_ranging_localization_is_refused(cli):
    p = cli("route", "--uwb", str(shipped_path("robots", "pozyx_uwb.yaml")))
    assert p.returncode == 2 and "--uwb: needs a localization that ranges" in p.stderr
