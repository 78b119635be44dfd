"""Planning on the thesis scenarios and driving the planned path, as a user runs it."""

import json

import pytest

from factory_sim.config.shipped import load_scenario
from factory_sim.missions import planner_bench
from factory_sim.missions.navigate import NavigationError, navigate


@pytest.fixture(scope="module")
def bench_rows(amr):
    loaded = [(name, load_scenario(name)[0]) for name in planner_bench.SCENARIOS]
    return {(r.scenario, r.planner): r for r in planner_bench.bench(loaded, amr, runs=6)}


def test_a_star_is_shorter_than_rrt_star_as_in_the_thesis(bench_rows):
    """(Processing times are compared by `factory-sim bench planners`, not timed in tests.)"""
    for scenario in planner_bench.SCENARIOS:
        a, r = bench_rows[scenario, "astar"], bench_rows[scenario, "rrtstar"]
        assert a.found == r.found == 6
        assert a.distance_m[0] < r.distance_m[0]


def test_rrt_star_varies_from_run_to_run_and_a_star_does_not(bench_rows):
    for scenario in planner_bench.SCENARIOS:
        assert bench_rows[scenario, "rrtstar"].distance_m[1] > 0.05
        assert bench_rows[scenario, "astar"].distance_m[1] < 0.05


def test_a_star_distances_match_the_thesis_scenarios(bench_rows):
    """The reconstructed maps give the thesis' A* distance and time within 3 %."""
    for scenario in planner_bench.SCENARIOS:
        row = bench_rows[scenario, "astar"]
        (_, _), (t, _), (d, _) = row.thesis
        assert row.distance_m[0] == pytest.approx(d, rel=0.03)
        assert row.executing_s[0] == pytest.approx(t, rel=0.03)


def test_the_driven_path_follows_the_planned_one(bench_rows):
    for row in bench_rows.values():
        for trip in row.runs:
            assert trip.drive.reached
            assert trip.drive.cross_track["mean"] < 0.02
            assert trip.drive.cross_track["max"] < 0.10


def test_the_driven_path_never_enters_an_obstacle(bench_rows):
    for row in bench_rows.values():
        trip = row.runs[0]
        scenario = load_scenario(row.scenario)[0]
        for x, y, _ in trip.drive.true_poses[::5]:
            assert not any(ob.contains((x, y)) for ob in scenario.obstacles)


def test_an_unreachable_goal_drives_to_the_nearest_reachable_point(amr):
    scenario, _ = load_scenario("thesis_planning_1.yaml")
    walled = scenario.__class__(**{**scenario.__dict__, "goal": (9.5, 9.5), "obstacles": (
        *scenario.obstacles, scenario.obstacles[0].__class__(
            name="plug", kind="box", min=(6.9, 2.0), max=(7.1, 2.8)))})
    r = navigate(walled, amr)
    assert not r.found and r.nearest is not None
    assert r.nearest[0] < 7.0   # it stays on the start's side of the walls
    assert r.drive is not None and r.drive.reached


@pytest.mark.parametrize(("start", "message"), [((0.0, 7.0), "inside an obstacle"),
                                               ((12.0, 3.0), "off the floor")])
def test_a_start_in_an_obstacle_or_off_the_floor_is_refused(amr, start, message):
    scenario, _ = load_scenario()
    with pytest.raises(NavigationError, match=message):
        navigate(scenario, amr, start=start)


def test_plan_command_json_and_plot(cli, tmp_path):
    png = tmp_path / "p.png"
    p = cli("plan", "--layout", "layouts/thesis_planning_1.yaml", "--start", "5,5", "--goal",
            "9.5,9.5", "--planner", "astar", "--json", "--plot", str(png))
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for key in ("found", "length_m", "planning_time_s", "nodes_expanded", "path"):
        assert key in d
    assert d["found"] and d["path"][0] == [5.0, 5.0] and d["path"][-1] == [9.5, 9.5]
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_plan_needs_nothing_but_the_layout(cli):
    p = cli("plan", "--layout", "thesis_avoid_3.yaml", "--planner", "wastar")
    assert p.returncode == 0, p.stderr
    assert "found" in p.stdout


@pytest.mark.parametrize(("args", "needle"), [
    (["--start", "0,7"], "--start"), (["--goal", "50,50"], "--goal"),
    (["--start", "five"], "--start"), (["--planner", "dijkstra"], "--planner"),
])
def test_plan_bad_input_is_one_line(cli, args, needle):
    p = cli("plan", *args)
    assert p.returncode == 2 and needle in p.stderr
    assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr


def test_bench_planners_prints_the_thesis_tables(cli):
    p = cli("bench", "planners", "--runs", "2")
    assert p.returncode == 0, p.stderr
    assert "42.61" in p.stdout and "13.24" in p.stdout and "rrtstar" in p.stdout


def test_working_route_command_reports_a_small_cross_track_error(cli, tmp_path):
    """§6.2: the robot keeps to the sampled spline of the user's waypoints."""
    png = tmp_path / "route.png"
    p = cli("route", "--route", "3,1;4,3;2,4;1,2", "--json", "--plot", str(png))
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["reached"] and d["clear"]
    assert d["cross_track"]["mean"] < 0.01 and d["cross_track"]["max"] < 0.05
    assert d["samples"] == pytest.approx(d["route_length_m"] / 0.2 + 1, abs=1.5)
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_working_route_with_odometry_feedback_drifts(amr):
    """Steering from the encoders alone, odometry errors take the robot off the route."""
    from factory_sim.missions.working_route import drive_route
    scenario, _ = load_scenario("open_floor.yaml")
    truth = drive_route(scenario, amr)
    blind = drive_route(scenario, amr, odometry_feedback=True)
    assert blind.drive.cross_track["mean"] > 5 * truth.drive.cross_track["mean"]


@pytest.mark.parametrize(("route", "needle"), [("9,9", "off the floor"), ("", "--route"),
                                               ("1;2", "--route")])
def test_working_route_bad_waypoints_are_one_line(cli, route, needle):
    p = cli("route", "--route", route)
    assert p.returncode == 2 and needle in p.stderr and p.stderr.count("\n") == 1
