"""Behaviour of the gas source search: the thesis' Eq. 4.15, the gradient climber and the bench."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim.config.gas import PlumeConfig
from factory_sim.search import STRATEGIES, make_strategy, run_search
from factory_sim.search.plume_fit import fit_log_quadratic
from factory_sim.search.thesis import COMPASS, ThesisSearch
from factory_sim.world.plume import Leak, make_plume

FLOOR = (0.0, 0.0, 10.0, 10.0)
PLUME = make_plume(PlumeConfig())


def cases(n: int = 20) -> list[tuple[int, tuple[float, float], tuple[float, float]]]:
    """Seeded (seed, source, start) triples on the open 10 x 10 m floor."""
    out = []
    for seed in range(n):
        draw = np.random.default_rng(1000 + seed)
        source = tuple(float(v) for v in draw.uniform(2.0, 8.0, 2))
        start = tuple(float(v) for v in draw.uniform(0.5, 9.5, 2))
        out.append((seed, source, start))
    return out


def outcomes(name: str, noise_std: float, n: int = 20) -> list:
    return [run_search(name, Leak(source, 0.0, PLUME), start, FLOOR, np.random.default_rng(seed),
                       noise_std=noise_std)
            for seed, source, start in cases(n)]


def rate(results: list) -> float:
    return float(np.mean([o.success for o in results]))


def test_registry_names_both_strategies_and_suggests_on_a_typo():
    """Strategies are chosen by name; a misspelt name fails with the closest match."""
    assert {"thesis", "gradient", "plume_fit"} <= set(STRATEGIES)
    with pytest.raises(ValueError, match="did you mean 'gradient'"):
        make_strategy("gradeint", np.random.default_rng(0))


def test_gradient_strategy_finds_the_leak_in_most_seeded_cases():
    """At the yaml's 0.5 % sensor noise the gradient climber succeeds in >= 90 % of cases."""
    assert rate(outcomes("gradient", 0.5)) >= 0.9


def test_thesis_strategy_finds_the_leak_on_the_open_floor():
    """Eq. 4.15 with the stopping rule succeeds in at least 90 % of cases at 0.5 % noise."""
    assert rate(outcomes("thesis", 0.5)) >= 0.9


def test_gradient_strategy_beats_the_thesis_strategy_when_the_sensor_is_noisy():
    """At 2 % noise the gradient fit averages the noise that misleads Eq. 4.15's pairwise tests."""
    assert rate(outcomes("gradient", 2.0)) > rate(outcomes("thesis", 2.0)) + 0.1


def test_plume_fit_finds_the_leak_with_far_fewer_samples():
    """Fitting the plume's shape needs a handful of samples where climbing needs dozens: at
    least 85 % successes with under half the thesis strategy's samples, as accurate."""
    fit, thesis = outcomes("plume_fit", 0.5), outcomes("thesis", 0.5)
    assert rate(fit) >= 0.85
    assert np.mean([len(o.targets) for o in fit]) < 0.5 * np.mean([len(o.targets) for o in thesis])
    errors = [o.source_error_m for o in fit if o.success]
    assert np.mean(errors) < 0.3


@settings(max_examples=100, deadline=None)
@given(sx=st.floats(-5, 5), sy=st.floats(-5, 5), spread=st.floats(2.0, 40.0),
       amount=st.floats(5.0, 90.0), seed=st.integers(0, 2**32 - 1))
def test_log_quadratic_fit_recovers_a_gaussian_plume_source(sx, sy, spread, amount, seed):
    """Exact readings of A·exp(-r²/L) from scattered points give the source back."""
    rng = np.random.default_rng(seed)
    points = np.array([sx, sy]) + rng.uniform(-3.0, 3.0, size=(8, 2))
    readings = amount * np.exp(-np.sum((points - (sx, sy)) ** 2, axis=1) / spread)
    keep = (readings > 0.5) & (readings < 99.0)
    centre = fit_log_quadratic(points, readings)
    if np.linalg.matrix_rank(np.column_stack((np.ones(keep.sum()), points[keep]))) < 3 \
            or keep.sum() < 4:
        return   # too few informative readings: the fit may rightly decline
    assert centre is not None
    assert np.hypot(centre[0] - sx, centre[1] - sy) < 1e-6


def test_log_quadratic_fit_declines_without_a_cap():
    """Readings that rise in a straight line have no peak to go to."""
    points = np.array([[0, 0], [1, 0], [0, 1], [1, 1], [2, 2]], dtype=float)
    assert fit_log_quadratic(points, 10.0 * np.exp(points.sum(axis=1))) is None


def test_thesis_keeps_its_direction_while_the_reading_rises():
    """A rising reading at the best position so far sends the robot one more step the same way."""
    search = ThesisSearch(np.random.default_rng(0), step_m=1.0, initial_heading=0)
    assert search.start((0.0, 0.0), 10.0, 0.0) == pytest.approx((1.0, 0.0))
    assert search.next_target((1.0, 0.0), 20.0, 1.0) == pytest.approx((2.0, 0.0))
    assert search.next_target((2.0, 0.0), 30.0, 2.0) == pytest.approx((3.0, 0.0))


def test_thesis_rising_below_the_best_adds_the_way_back_to_the_best():
    """Rising yet below the best seen, the target is Actual + d + d̄, i.e. Higher + d."""
    search = ThesisSearch(np.random.default_rng(0), step_m=1.0, initial_heading=0)
    search.start((0.0, 0.0), 50.0, 0.0)
    search.next_target((1.0, 0.0), 10.0, 1.0)  # falls: turns to an opposite diagonal
    assert search.next_target((1.0, 1.0), 20.0, 2.0) == pytest.approx((0.0, 1.0))


def test_thesis_turns_from_a_horizontal_to_the_opposite_diagonal_on_the_best_side():
    """Falling while heading east or west turns to a diagonal pointing back, towards the best."""
    search = ThesisSearch(np.random.default_rng(0), step_m=1.0, initial_heading=0)
    search.start((0.0, 0.0), 50.0, 0.0)                  # the best, at the origin
    first_turn = np.subtract(search.next_target((1.0, 0.0), 10.0, 1.0), (1.0, 0.0))
    # Heading east, the best straight behind: either opposite diagonal, NW or SW, is legal.
    diag = next(k for k in (3, 5) if np.allclose(first_turn, COMPASS[k]))
    back_to_best = search.next_target(tuple((1.0, 0.0) + COMPASS[diag]), 20.0, 2.0)
    assert back_to_best == pytest.approx(tuple(COMPASS[diag]))   # Higher + d
    # That move ran west; falling there turns to the opposite diagonal facing the best.
    target = search.next_target(back_to_best, 15.0, 3.0)
    towards_best = 7 if diag == 3 else 1
    assert np.subtract(target, back_to_best) == pytest.approx(COMPASS[towards_best])


def test_thesis_turns_from_a_diagonal_to_the_opposite_horizontal_on_the_best_side():
    """Falling while heading north-east turns west or south, whichever faces the best reading."""
    search = ThesisSearch(np.random.default_rng(0), step_m=1.0, initial_heading=0)
    search.start((0.0, 0.0), 90.0, 0.0)                  # the best, at the origin
    search.next_target((1.0, 0.0), 10.0, 1.0)            # fell
    search.next_target((1.0, 1.0), 20.0, 2.0)            # rose, below the best
    target = search.next_target((2.0, 3.0), 15.0, 3.0)   # moved about north-east and fell
    assert target == pytest.approx((2.0, 2.0))           # south: the best is more below than left


@pytest.mark.parametrize("name", ["thesis", "gradient", "plume_fit"])
def test_stopping_rule_ends_the_search_on_a_noisy_peak(name):
    """Started at the source, each strategy declares it within a minute rather than circling."""
    out = run_search(name, Leak((5.0, 5.0), 0.0, PLUME), (5.0, 5.0), FLOOR,
                     np.random.default_rng(3), noise_std=0.5, time_cap_s=600.0)
    assert out.found and out.found_time_s < 60.0
    assert out.source_error_m < 1.0


@pytest.mark.parametrize("name", ["thesis", "gradient", "plume_fit"])
def test_same_seed_gives_the_same_outcome(name):
    """One seed drives the strategy and the noise, so a rerun retraces the same targets."""
    def run(seed: int):
        return run_search(name, Leak((7.0, 4.0), 0.0, PLUME), (1.0, 1.0), FLOOR,
                          np.random.default_rng(seed), noise_std=1.0)
    assert run(11) == run(11)
    assert run(11).targets != run(12).targets


def test_bench_keeps_the_robot_on_the_floor_and_stops_at_the_time_cap():
    """Targets are clipped to the floor and a search that cannot finish is cut at the cap."""
    out = run_search("thesis", Leak((5.0, 5.0), 0.0, PLUME), (0.5, 0.5), FLOOR,
                     np.random.default_rng(0), time_cap_s=5.0)
    assert not out.found and out.found_time_s is None and not out.success
    assert out.path_length_m <= 0.267 * 5.0 + 1e-9
    assert all(0.0 <= x <= 10.0 and 0.0 <= y <= 10.0 for x, y in out.targets)
