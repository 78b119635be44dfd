"""Driving on the map the LIDAR builds: collisions over the thesis scenarios, planners and seeds.

    python benchmarks/bench_unknown_map.py [--seeds 10] [--workers N]

Each thesis scenario with a goal is driven from its start to its goal by every planner with the
obstacles unknown at the start (`factory-sim plan --unknown-map`), one run per seed. Collisions
are pymunk's, of the robot's true footprint against the true obstacles and the floor's fence.
Per scenario and planner: runs, goals reached, collisions summed, replans and the driven path
length (mean and range). Target: 0 collisions in every run.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from factory_sim.config.shipped import load_amr, load_scenario
from factory_sim.missions.explore import plan_unknown
from factory_sim.missions.patrol import load_lidar
from factory_sim.planning import PLANNERS

SCENARIOS = ("thesis_avoid_1.yaml", "thesis_avoid_2.yaml", "thesis_avoid_3.yaml",
             "thesis_planning_1.yaml", "thesis_planning_2.yaml")


def run_one(name: str, planner: str, seed: int) -> dict:
    """One drive, reduced to the benchmark's numbers."""
    scenario, source = load_scenario(name)
    r = plan_unknown(scenario, load_amr(), load_lidar(), planner=planner, seed=seed,
                     source=source)
    return {"scenario": name, "planner": planner, "seed": seed, "reached": r.reached,
            "collisions": r.collisions, "replans": r.replans, "length": r.path_length_m}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args(argv)
    jobs = [(n, p, s) for n in SCENARIOS for p in sorted(PLANNERS) for s in range(args.seeds)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(run_one, *zip(*jobs, strict=True)))
    head = (f"{'scenario':<24} {'planner':<8} {'runs':>4} {'reached':>7} {'collisions':>10} "
            f"{'replans':>8} {'path m mean [min, max]':>24}")
    print(head)
    print("-" * len(head))
    for name in SCENARIOS:
        for planner in sorted(PLANNERS):
            group = [r for r in rows if r["scenario"] == name and r["planner"] == planner]
            lengths = [r["length"] for r in group]
            print(f"{name:<24} {planner:<8} {len(group):>4} "
                  f"{sum(r['reached'] for r in group):>7} "
                  f"{sum(r['collisions'] for r in group):>10} "
                  f"{sum(r['replans'] for r in group) / len(group):>8.1f} "
                  f"{sum(lengths) / len(lengths):>8.2f} [{min(lengths):.2f}, {max(lengths):.2f}]")
    hits = [r for r in rows if r["collisions"]]
    print(f"\ntarget: 0 collisions in {len(rows)} runs: {'MET' if not hits else 'NOT MET'}"
          + "".join(f"\n  {r['scenario']} {r['planner']} seed {r['seed']}: "
                    f"{r['collisions']} collisions" for r in hits))
    print(f"wall time {time.perf_counter() - t0:.1f} s")
    return 0 if not hits else 1


if __name__ == "__main__":
    sys.exit(main())
