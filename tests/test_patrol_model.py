"""The patrol as a model on one simpy clock: stepping, hooks, seeds, a shared clock with the
fleet, and one control loop and one LIDAR schedule in the whole package."""

import ast
import math
from pathlib import Path

import numpy as np
import pytest
import simpy

import factory_sim as fs
from factory_sim.missions.navigate import NavigationError
from factory_sim.missions.patrol import PatrolModel, run_patrol

PACKAGE = Path(fs.__file__).resolve().parent


@pytest.fixture(scope="module")
def amr():
    return fs.load_amr()


@pytest.fixture(scope="module")
def gas_2():
    return fs.load_scenario("thesis_gas_2.yaml")


def _outcome(result):
    d = result.to_dict()
    del d["wall_time_s"], d["speed_over_real_time"]
    return d


def test_stepping_then_running_gives_the_batch_patrol(gas_2, amr):
    scenario, source = gas_2
    batch = run_patrol(scenario, amr, seed=1, source=source, max_time_s=120)
    model = PatrolModel(scenario, amr, seed=1, source=source, max_time_s=120)
    for _ in range(700):
        model.step()
    assert model.t_s == pytest.approx(28.0) and model.loop.steps == 700
    model.run()
    stepped = model.result()
    assert _outcome(stepped) == _outcome(batch)
    assert np.array_equal(stepped.trace, batch.trace)


def test_the_hooks_tell_of_the_alarm_every_sweep_and_the_declaration(gas_2, amr):
    scenario, source = gas_2
    seen = {"alarm": [], "scan": [], "declare": []}
    model = PatrolModel(scenario, amr, seed=1, source=source,
                        on_alarm=lambda m: seen["alarm"].append((m.t_s, m.state)),
                        on_scan=lambda m, scan: seen["scan"].append(scan.time_s),
                        on_declare=lambda m: seen["declare"].append((m.t_s, m.estimate)))
    model.run()
    result = model.result()
    assert seen["alarm"] == [(result.detection_time_s, "route")]
    assert result.found and len(seen["declare"]) == 1
    declared_at, _ = seen["declare"][0]
    assert result.detection_time_s < declared_at <= result.found_time_s
    # the LIDAR sweeps every 0.1 s of the patrol, from time 0, on the patrol's clock
    times = np.array(seen["scan"])
    assert times[0] == 0.0 and np.allclose(np.diff(times), 0.1)
    assert result.sim_time_s - 0.1 < times[-1] <= result.sim_time_s


def test_a_model_takes_a_seed_or_an_rng_never_both(gas_2, amr):
    scenario, source = gas_2
    with pytest.raises(NavigationError, match="seed or an rng"):
        PatrolModel(scenario, amr, seed=1, rng=np.random.default_rng(1))
    with pytest.raises(fs.FactorySimError, match="seed or an rng"):
        fs.FloorModel(fs.Floor(*fs.load_layout()), seed=1, rng=np.random.default_rng(1))
    by_rng = [PatrolModel(scenario, amr, rng=np.random.default_rng(7), source=source,
                          max_time_s=60) for _ in range(2)]
    for model in by_rng:
        model.run()
    assert np.array_equal(by_rng[0].result().trace, by_rng[1].result().trace)


def test_an_unknown_strategy_fails_when_the_model_is_made(gas_2, amr):
    with pytest.raises(fs.FactorySimError, match="thesis"):
        PatrolModel(gas_2[0], amr, search="thesiss")


def test_a_patrol_runs_on_a_clock_it_is_given_and_stops_where_asked(gas_2, amr):
    scenario, source = gas_2
    env = simpy.Environment()
    ticks = []

    def watch():
        while True:
            ticks.append(env.now)
            yield env.timeout(5.0)

    env.process(watch())
    model = PatrolModel(scenario, amr, seed=1, source=source, env=env)
    model.run(until=20.0)   # as simpy's own `run`: what is due at 20 s is left for later
    assert env.now == 20.0 and model.loop.steps == 499 and not model.finished
    assert ticks == [0.0, 5.0, 10.0, 15.0]
    model.step()
    assert model.t_s == pytest.approx(20.0) and ticks[-1] == 20.0


def test_the_fleet_works_on_the_patrols_clock_and_stops_at_the_alarm(amr):
    scenario, source = fs.load_scenario("patrol_factory.yaml")
    model = PatrolModel(scenario, amr, seed=0, source=source, max_time_s=200)
    assert model.fleet.run.env is model.env
    model.run()
    result = model.result()
    fleet = result.fleet
    assert result.detected and fleet.stopped_at_s == result.detection_time_s
    # nothing an AGV began after the alarm happened; what it had begun it left standing
    assert all(r[0] <= fleet.stopped_at_s for r in fleet.event_log.records)
    assert fleet.delivered > 0 and fleet.collisions == 0 and result.collisions == 0
    assert len(fleet.footprints) == sum(p is not None for p in fleet.positions)


def test_one_control_loop_and_one_lidar_schedule_in_the_package():
    """Only `robot/loop.py` moves the AMR's body and sweeps its LIDAR."""
    movers, sweepers = set(), set()
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                owner = ast.unparse(node.func.value)
                if node.func.attr in ("move", "settle") and "body" in owner:
                    movers.add(path.relative_to(PACKAGE).as_posix())
                if node.func.attr == "scan" and "lidar" in owner.lower():
                    sweepers.add(path.relative_to(PACKAGE).as_posix())
    assert movers == {"robot/loop.py"} and sweepers == {"robot/loop.py"}
    assert not (PACKAGE / "missions" / "fleet_clock.py").exists()


def test_the_top_level_exports_the_models():
    assert fs.PatrolModel is PatrolModel and callable(fs.run_shift) and fs.FloorModel
    assert {"PatrolModel", "PatrolResult", "FloorModel", "run_patrol"} <= set(fs.__all__)


def test_a_leak_that_waits_begins_on_the_clock(gas_2, amr):
    """`leak_time_s=inf` waits for `start_leak`; the plume is zero until the leak's event."""
    scenario, source = gas_2
    model = PatrolModel(scenario, amr, seed=1, source=source, leak_time_s=math.inf)
    for _ in range(250):
        model.step()
    assert model.leak is None and model.body.leak is None and model.detection_time_s is None
    model.start_leak(start_s=model.t_s + 2.0)
    for _ in range(49):
        model.step()
    assert model.body.leak is None          # 2 s have not passed
    for _ in range(2):
        model.step()
    assert model.body.leak is model.leak and model.leak.start_s == pytest.approx(12.0)
