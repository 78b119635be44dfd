"""MAPF grid floors: the MovingAI reader, the solver (LaCAM over PIBT), the independent
validator and the `factory-sim mapf` command."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim.mapf import (
    InvalidSolution,
    check_solution,
    load_instance,
    parse_log,
    solve,
)
from factory_sim.mapf.grid import GridGraph

ROOT = Path(__file__).parents[1]


def write_instance(folder: Path, rows: list[str], agents, name="m") -> tuple[str, str]:
    """A .map of `rows` and a .scen of `agents` ((sx, sy), (gx, gy)) pairs in `folder`."""
    h, w = len(rows), len(rows[0])
    map_file, scen_file = folder / f"{name}.map", folder / f"{name}.scen"
    map_file.write_text(f"type octile\nheight {h}\nwidth {w}\nmap\n" + "\n".join(rows) + "\n")
    lines = ["version 1"] + [f"0\t{name}.map\t{w}\t{h}\t{sx}\t{sy}\t{gx}\t{gy}\t0"
                             for (sx, sy), (gx, gy) in agents]
    scen_file.write_text("\n".join(lines) + "\n")
    return str(map_file), str(scen_file)


def checked(instance, plan):
    return check_solution(instance.grid.free, [e.start for e in instance.agents],
                          [e.goal for e in instance.agents], plan.timesteps)


# --- the solver, checked by the validator ----------------------------------------------------

@st.composite
def small_instances(draw):
    """A random map of up to 9 x 9 cells, 0-30 % blocked, and up to a third as many agents as
    its largest region has cells, with distinct starts and distinct goals in that region."""
    w, h = draw(st.integers(3, 9)), draw(st.integers(2, 9))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    free = rng.random((h, w)) >= draw(st.floats(0.0, 0.3))
    if not free.any():
        free[0, 0] = True
    labels = GridGraph(free).component
    region = np.flatnonzero(free.ravel() & (labels == np.bincount(
        labels[free.ravel()]).argmax()))
    n = draw(st.integers(1, max(1, min(8, region.size // 3))))
    starts = rng.choice(region, n, replace=False)
    goals = rng.choice(region, n, replace=False)
    rows = ["".join("." if f else "@" for f in row) for row in free]
    return rows, [((s % w, s // w), (g % w, g // w)) for s, g in zip(starts, goals, strict=True)]


@settings(max_examples=60, deadline=None)
@given(small_instances(), st.integers(0, 3))
def test_every_solution_passes_the_validator(tmp_path_factory, case, seed):
    rows, agents = case
    instance = load_instance(*write_instance(tmp_path_factory.mktemp("m"), rows, agents),
                             len(agents))
    plan = solve(instance, 2.0, seed)
    # a dense unsolvable instance can take the exhaustive search longer than that to prove
    assert plan.solved or not plan.timesteps
    if plan.solved:
        costs = checked(instance, plan)
        assert costs.soc >= costs.soc_lb == plan.soc_lb
        assert costs.makespan == len(plan.timesteps) - 1
        assert costs.makespan >= max(GridGraph(instance.grid.free).distance_rows([g])[g][s]
                                     for s, g in zip(instance.starts, instance.goals,
                                                     strict=True))


def test_a_swap_in_a_corridor_with_a_pocket_is_solved(tmp_path):
    """PIBT alone does not swap two agents through a side pocket; the search does."""
    instance = load_instance(*write_instance(tmp_path, ["...", "@.@"],
                                             [((0, 0), (2, 0)), ((2, 0), (0, 0))]), 2)
    plan = solve(instance, 5.0)
    assert plan.solved
    assert checked(instance, plan).soc >= 4 + 2   # one of them detours through the pocket


def test_a_swap_in_a_bare_corridor_is_proved_unsolvable(tmp_path):
    instance = load_instance(*write_instance(tmp_path, ["...."],
                                             [((0, 0), (3, 0)), ((3, 0), (0, 0))]), 2)
    plan = solve(instance, 5.0)
    assert not plan.solved and plan.proved_unsolvable


def shipped_random(agents: int):
    bench = ROOT / "benchmarks" / "mapf"
    return load_instance(str(bench / "random-32-32-20.map"),
                         str(bench / "random-32-32-20-random-1.scen"), agents)


@pytest.mark.parametrize("seed", range(3))
def test_lacam_solves_the_shipped_random_map_at_100_agents(seed):
    instance = shipped_random(100)
    plan = solve(instance, 30.0, seed, improve=False)
    costs = checked(instance, plan)
    assert costs.soc == plan.first_soc >= costs.soc_lb > 0


@pytest.mark.parametrize("seed", range(2))
def test_refinement_keeps_the_solution_valid_and_never_raises_soc(seed):
    instance = shipped_random(30)
    first = solve(instance, 30.0, seed, improve=False)
    refined = solve(instance, 30.0, seed)
    assert refined.first_soc == checked(instance, first).soc
    assert checked(instance, refined).soc <= refined.first_soc


# --- the validator catches broken solutions --------------------------------------------------

FREE_3X3 = np.array([[True, True, True], [True, False, True], [True, True, True]])
STARTS, GOALS = [(0, 0), (2, 0)], [(2, 0), (0, 0)]
# agent 0 goes round the top, agent 1 round the bottom of the 3 x 3 ring
GOOD = [[(0, 0), (2, 0)], [(1, 0), (2, 1)], [(2, 0), (2, 2)], [(2, 0), (1, 2)],
        [(2, 0), (0, 2)], [(2, 0), (0, 1)], [(2, 0), (0, 0)]]


def test_the_validator_counts_soc_makespan_and_the_lower_bound():
    costs = check_solution(FREE_3X3, STARTS, GOALS, GOOD)
    assert (costs.soc, costs.makespan, costs.soc_lb) == (2 + 6, 6, 2 + 2)


def planted(t, agent, xy, base=GOOD):
    solution = [list(row) for row in base]
    solution[t][agent] = xy
    return solution


@pytest.mark.parametrize(("solution", "needle"), [
    ([[(0, 0), (2, 0)], [(1, 0), (1, 0)], [(2, 0), (0, 0)]],
     "timestep 1: agents 0 and 1 are both at (1,0) (vertex conflict)"),
    ([[(0, 0), (2, 0)], [(0, 0), (1, 0)], [(1, 0), (0, 0)], [(2, 0), (0, 0)]],
     "timestep 2: agents 0 and 1 swap between (0,0) and (1,0) (edge conflict)"),
    (planted(2, 1, (1, 2)), "timestep 2: agent 1 jumps from (2,1) to (1,2)"),
    (planted(1, 0, (1, 1)), "timestep 1: agent 0 at (1,1) is on a blocked cell"),
    (planted(1, 0, (0, -1)), "off the 3 x 3 map"),
    (planted(0, 1, (2, 1)), "timestep 0: agent 1 is at (2,1), its start is (2,0)"),
    (GOOD[:-1], "timestep 5: agent 1 is at (0,1), its goal is (0,0)"),
    ([*GOOD[:3], [(2, 0)], *GOOD[3:]], "timestep 3: 1 positions for 2 agents"),
])
def test_the_validator_catches(solution, needle):
    with pytest.raises(InvalidSolution) as err:
        check_solution(FREE_3X3, STARTS, GOALS, solution)
    assert needle in str(err.value)


def test_a_swap_is_caught_even_when_the_starts_are_swapped_back():
    ring = [[(0, 0), (1, 0)], [(1, 0), (0, 0)]]
    with pytest.raises(InvalidSolution, match=r"timestep 1: agents 0 and 1 swap"):
        check_solution(FREE_3X3, ring[0], ring[1], ring)


# --- the command and its log -----------------------------------------------------------------

def test_the_log_round_trips_and_agrees_with_json(cli, tmp_path):
    bench = ROOT / "benchmarks" / "mapf"
    out = tmp_path / "solution.txt"
    p = cli("mapf", "--map", str(bench / "random-32-32-20.map"),
            "--scen", str(bench / "random-32-32-20-random-1.scen"), "--agents", "40",
            "--json", "--output", str(out), "--seed", "3")
    assert p.returncode == 0, p.stderr
    result = json.loads(p.stdout)
    header, timesteps = parse_log(out.read_text(), str(out))
    assert list(header)[:8] == ["agents", "map_file", "solver", "solved", "soc", "soc_lb",
                                "makespan", "comp_time"]
    assert header["solved"] == "1" and result["solved"] is True
    for key in ("soc", "soc_lb", "makespan", "agents"):
        assert int(header[key]) == result[key]
    assert header["map_file"] == "random-32-32-20.map"
    instance = load_instance(str(bench / "random-32-32-20.map"),
                             str(bench / "random-32-32-20-random-1.scen"), 40)
    costs = check_solution(instance.grid.free, [e.start for e in instance.agents],
                           [e.goal for e in instance.agents], timesteps)
    assert (costs.soc, costs.soc_lb, costs.makespan) == (result["soc"], result["soc_lb"],
                                                         result["makespan"])
    assert len(timesteps) == result["makespan"] + 1
    assert all(line.endswith("),") for line in out.read_text().split("solution=\n")[1]
               .splitlines())


def test_an_unsolvable_instance_exits_1_with_solved_0(cli, tmp_path):
    map_file, scen_file = write_instance(tmp_path, ["...."], [((0, 0), (3, 0)),
                                                              ((3, 0), (0, 0))])
    out = tmp_path / "s.txt"
    p = cli("mapf", "--map", map_file, "--scen", scen_file, "--agents", "2", "--output",
            str(out))
    assert p.returncode == 1
    assert p.stderr.count("\n") == 1 and "no solution exists" in p.stderr
    header, timesteps = parse_log(out.read_text())
    assert header["solved"] == "0" and timesteps == []


GOOD_MAP = ["....", ".@..", "...."]


@pytest.mark.parametrize(("map_text", "scen_rows", "agents", "where", "needle"), [
    ("type octile\nheight 3\nwidth 4\nmap\n....\n.@..\n", None, 1, "m.map:7",
     "the map has 2 rows, its header says height 3"),
    ("type octile\nheight 3\nwidth 4\nmap\n....\n.@x.\n....\n", None, 1, "m.map:6",
     "column 3: 'x' is not a cell"),
    ("type octile\nheight 3\nwidth 5\nmap\n....\n.@..\n....\n", None, 1, "m.map:5",
     "row 0 has 4 cells, the header says width 5"),
    ("type hex\nheight 3\nwidth 4\nmap\n", None, 1, "m.map:1", "not a grid map type"),
    ("type octile\nheight -3\nwidth 4\nmap\n", None, 1, "m.map:2", "height: '-3'"),
    ("type octile\nheight 3000\nwidth 4000\nmap\n", None, 1, "m.map:3", "MAX_MAPF_CELLS"),
    (None, ["0\tm.map\t4\t3\t1\t1\t0\t0\t0"], 1, "m.scen:2", "start (1,1) is on a blocked cell"),
    (None, ["0\tm.map\t4\t3\t0\t0\t1\t1\t0"], 1, "m.scen:2", "goal (1,1) is on a blocked cell"),
    (None, ["0\tm.map\t4\t3\t4\t0\t0\t0\t0"], 1, "m.scen:2", "start (4,0) is off the 4 x 3 map"),
    (None, ["0\tm.map\t4\t3\t0\t0\t3\t2\t0", "0\tm.map\t4\t3\t0\t0\t2\t2\t0"], 2, "m.scen:3",
     "start (0,0) is also the start of the agent on line 2"),
    (None, ["0\tm.map\t4\t3\t0\t0\t3\t2\t0", "0\tm.map\t4\t3\t1\t0\t3\t2\t0"], 2, "m.scen:3",
     "goal (3,2) is also the goal of the agent on line 2"),
    (None, ["0\tm.map\t4\t3\t0\t0\t3\t2\t0"], 2, "m.scen",
     "the scenario has 1 agents, fewer than the 2 asked for"),
    (None, ["0\tm.map\t4\t3\t0\t0\t3"], 1, "m.scen:2", "expected 9 tab-separated fields"),
    (None, ["0\tm.map\t4\t3\t0\tx\t3\t2\t0"], 1, "m.scen:2", "start y: 'x' is not a whole"),
    (None, ["0\tm.map\t5\t3\t0\t0\t3\t2\t0"], 1, "m.scen:2", "the scenario's map is 5 x 3"),
    (None, ["0\tm.map\t4\t3\t0\t0\t3\t2\tnan"], 1, "m.scen:2", "optimal length: 'nan'"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(cli, tmp_path, map_text, scen_rows,
                                                          agents, where, needle):
    map_file, scen_file = write_instance(tmp_path, GOOD_MAP, [((0, 0), (3, 2))])
    if map_text is not None:
        Path(map_file).write_text(map_text)
    if scen_rows is not None:
        Path(scen_file).write_text("version 1\n" + "\n".join(scen_rows) + "\n")
    out = tmp_path / "s.txt"
    p = cli("mapf", "--map", map_file, "--scen", scen_file, "--agents", str(agents),
            "--output", str(out))
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and where in p.stderr and needle in p.stderr, p.stderr
    assert not out.exists()


def test_an_unreachable_goal_names_its_line(cli, tmp_path):
    map_file, scen_file = write_instance(tmp_path, ["..@..", "..@.."],
                                         [((0, 0), (1, 1)), ((0, 1), (4, 1))])
    p = cli("mapf", "--map", map_file, "--scen", scen_file, "--agents", "2")
    assert p.returncode == 2
    assert "m.scen:3: goal (4,1) cannot be reached from start (0,1)" in p.stderr


@pytest.mark.parametrize(("args", "needle"), [
    (["--agents", "0"], "--agents"), (["--time-limit", "0"], "--time-limit: must be > 0"),
    (["--time-limit", "nan"], "--time-limit"), (["--agents", "10001"], "--agents"),
])
def test_bad_options_exit_2(cli, tmp_path, args, needle):
    map_file, scen_file = write_instance(tmp_path, GOOD_MAP, [((0, 0), (3, 2))])
    p = cli("mapf", "--map", map_file, "--scen", scen_file, "--agents", "1", *args)
    assert p.returncode == 2 and needle in p.stderr and p.stderr.count("\n") == 1


def test_the_instance_tool_is_deterministic_and_made_the_shipped_files(tmp_path):
    subprocess.run([sys.executable, str(ROOT / "tools" / "make_mapf_instances.py"),
                    "--seed", "1", "--out", str(tmp_path)], check=True, capture_output=True)
    shipped = ROOT / "benchmarks" / "mapf"
    for made in tmp_path.iterdir():
        assert made.read_text() == (shipped / made.name).read_text()
    warehouse = load_instance(str(shipped / "warehouse-161-63.map"),
                              str(shipped / "warehouse-161-63-random-1.scen"), 1000)
    assert (warehouse.grid.width, warehouse.grid.height) == (161, 63)
    assert len(set(warehouse.starts)) == len(set(warehouse.goals)) == 1000


def test_every_movingai_cell_letter_reads_as_free_or_blocked(tmp_path):
    from factory_sim.mapf import read_map
    path = tmp_path / "letters.map"
    path.write_text("type octile\nheight 2\nwidth 4\nmap\n.GS@\nOTW.\n")
    assert read_map(str(path)).free.tolist() == [[True, True, True, False],
                                                 [False, False, False, True]]


@settings(max_examples=40, deadline=None)
@given(st.integers(3, 6), st.integers(3, 6), st.data())
def test_an_open_grid_with_two_free_cells_is_always_solved(tmp_path_factory, w, h, data):
    """On a biconnected graph that is not a cycle, with two cells to spare, every instance has
    a solution (Kornhauser et al.), so a complete solver must find one."""
    n = data.draw(st.integers(1, w * h - 2))
    cells = data.draw(st.permutations(range(w * h)))
    goals = data.draw(st.permutations(range(w * h)))
    agents = [((s % w, s // w), (g % w, g // w)) for s, g in zip(cells[:n], goals[:n],
                                                                  strict=True)]
    instance = load_instance(*write_instance(tmp_path_factory.mktemp("m"), ["." * w] * h,
                                             agents), n)
    plan = solve(instance, 60.0, improve=False)
    assert plan.solved
    checked(instance, plan)


@pytest.mark.slow
def test_a_long_solve_shows_its_progress_in_a_pipe(cli):
    """While the solution is improved (seconds of the time limit), lines go to stderr even
    when it is not a terminal; `--quiet` leaves only the result."""
    bench = Path(__file__).resolve().parents[1] / "benchmarks" / "mapf"
    args = ("mapf", "--map", str(bench / "warehouse-161-63.map"), "--scen",
            str(bench / "warehouse-161-63-random-1.scen"), "--agents", "200",
            "--time-limit", "3", "--json")
    p = cli(*args)
    assert p.returncode == 0 and json.loads(p.stdout)["solved"]
    lines = p.stderr.splitlines()
    assert lines and all(line.startswith("mapf: 200 agents, seconds of the limit: ")
                         for line in lines)
    assert lines[-1].startswith("mapf: 200 agents, seconds of the limit: 3/3, done in")
    quiet = cli(*args, "--quiet")
    assert quiet.returncode == 0 and quiet.stderr == ""
