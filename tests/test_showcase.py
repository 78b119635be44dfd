"""The demonstration a new user runs first: `factory-sim patrol` with every default."""

from factory_sim.cli import build_parser
from factory_sim.cli.patrol_cmd import DEFAULT_PATROL
from factory_sim.config.shipped import load_amr, load_scenario
from factory_sim.missions.patrol import run_patrol
from factory_sim.search import DEFAULT_STRATEGY, STRATEGIES
from factory_sim.study.params import PatrolParams


def test_the_default_strategy_is_a_registered_one_and_every_default_names_it():
    assert DEFAULT_STRATEGY in STRATEGIES
    assert build_parser().parse_args(["patrol"]).search == DEFAULT_STRATEGY
    assert build_parser().parse_args(["serve"]).search == DEFAULT_STRATEGY
    assert PatrolParams().search == DEFAULT_STRATEGY


def test_the_default_patrol_finds_the_leak():
    """`factory-sim patrol` as it comes: the default floor, strategy, planner, seed and cap."""
    args = build_parser().parse_args(["patrol"])
    scenario, source = load_scenario(DEFAULT_PATROL)
    r = run_patrol(scenario, load_amr(), planner=args.planner, search=args.search,
                   seed=args.seed, max_time_s=float(args.max_time), source=source)
    assert r.detected and r.found and r.success
    assert r.source_error_m <= 1.0 and r.min_distance_to_source_m <= 0.5
    assert r.collisions == 0
