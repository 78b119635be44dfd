"""How much faster than real time a whole patrol-and-search runs, per scenario and strategy.

    python benchmarks/bench_patrol.py [--repeats 3]

Each shipped gas scenario is patrolled by every search strategy (seed 0) to the declared source:
the route with gas sensing and LIDAR mapping, the leak alarm, the search with replanning. The
ratio is simulated time over wall time, the best of `--repeats`, so it is the simulator's own
speed and not the machine's other load. Target: at least 50x real time. The compiled A* and ray
caster of the `fast` extra are used when installed, as in a user's run.
"""

from __future__ import annotations

import argparse

from factory_sim.config.shipped import load_amr, load_scenario
from factory_sim.missions.patrol import run_patrol
from factory_sim.search import STRATEGIES

SCENARIOS = ("patrol_factory.yaml", "thesis_gas_1.yaml", "thesis_gas_2.yaml")
TARGET = 50.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    repeats = parser.parse_args().repeats
    amr = load_amr()
    print(f"{'scenario':<22} {'strategy':<10} {'simulated s':>12} {'wall s':>8} "
          f"{'x real time':>12}")
    worst = float("inf")
    for name in SCENARIOS:
        scenario, source = load_scenario(name)
        run_patrol(scenario, amr, source=source)   # loads the compiled kernels once
        for strategy in sorted(STRATEGIES):
            runs = [run_patrol(scenario, amr, search=strategy, source=source)
                    for _ in range(repeats)]
            best = min(runs, key=lambda r: r.wall_time_s)
            ratio = best.sim_time_s / best.wall_time_s
            worst = min(worst, ratio)
            print(f"{name:<22} {strategy:<10} {best.sim_time_s:12.1f} {best.wall_time_s:8.2f} "
                  f"{ratio:12.0f}")
    print(f"slowest: {worst:.0f}x real time (target >= {TARGET:.0f}x)")


if __name__ == "__main__":
    main()
