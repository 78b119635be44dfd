"""Collisions of the patrolling AMR on the random floors of `bench_search.py`, per planner.

    python benchmarks/bench_patrol_collisions.py [--scenarios 100] [--planner rrtstar]
                                                 [--search thesis ...] [--workers N]

Each of the seeded random floors of `bench_search.py` (the same floors, leaks and seeds) is
patrolled as `factory-sim patrol --planner P` patrols it: the working route, the alarm, the
search on the map the LIDAR builds, replanning when the path ahead is blocked. Collisions are
pymunk's, the robot's true footprint against the true boxes and the floor's fence. Per search
strategy: runs, runs with a collision, collisions summed, replans. Target: 0 collisions.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from bench_search import TIME_CAP_S, make_scenario

from factory_sim.config.shipped import load_amr
from factory_sim.missions.navigate import robot_radius_m
from factory_sim.missions.patrol import run_patrol
from factory_sim.planning import PLANNERS
from factory_sim.search import STRATEGIES


def run_one(index: int, base_seed: int, planner: str, search: str) -> dict:
    """One patrol of scenario `index`, reduced to its collisions and replans."""
    amr = load_amr()
    scenario = make_scenario(index, base_seed, robot_radius_m(amr))
    r = run_patrol(scenario, amr, planner=planner, search=search, seed=base_seed + index,
                   max_time_s=TIME_CAP_S)
    return {"index": index, "search": search, "collisions": r.collisions,
            "replans": r.replans, "found": r.found}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", type=int, default=100)
    ap.add_argument("--planner", default="rrtstar", choices=PLANNERS.names())
    ap.add_argument("--search", nargs="+", default=["thesis"], choices=STRATEGIES.names())
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--seed", type=int, default=2024)
    args = ap.parse_args(argv)
    jobs = [(i, args.seed, args.planner, s) for s in args.search for i in range(args.scenarios)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(run_one, *zip(*jobs, strict=True)))
    print(f"{args.scenarios} floors, planner {args.planner}, cap {TIME_CAP_S:g} s")
    print(f"{'search':<10} {'runs':>5} {'found':>6} {'with collision':>15} {'collisions':>11} "
          f"{'replans':>8}")
    for search in args.search:
        group = [r for r in rows if r["search"] == search]
        print(f"{search:<10} {len(group):>5} {sum(r['found'] for r in group):>6} "
              f"{sum(r['collisions'] > 0 for r in group):>15} "
              f"{sum(r['collisions'] for r in group):>11} "
              f"{sum(r['replans'] for r in group) / len(group):>8.1f}")
    hits = [r for r in rows if r["collisions"]]
    print(f"target: 0 collisions in {len(rows)} runs: {'MET' if not hits else 'NOT MET'}"
          + "".join(f"\n  floor {r['index']} {r['search']}: {r['collisions']} collisions"
                    for r in hits))
    print(f"wall time {time.perf_counter() - t0:.1f} s")
    return 0 if not hits else 1


if __name__ == "__main__":
    sys.exit(main())
