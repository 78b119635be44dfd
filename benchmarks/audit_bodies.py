"""The body audit over many runs: every round-3 arrangement x 1-3 AGVs x both starts, random
rounds with machine delays (2-5 AGVs, both dispatchers), and random shifts on the factory grid
(2-20 AGVs, 5-60 minutes, random seeds and starts).

    python benchmarks/audit_bodies.py [--rounds 1000] [--shifts 1000]

Prints how many runs overlapped bodies, deadlocked or lost a part (all should be 0), and the
round times against one AGV's.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from factory_sim.competition import arrangements, run_round
from factory_sim.config.layout import DelayConfig
from factory_sim.config.shipped import load_layout
from factory_sim.floor import Floor
from factory_sim.shift import run_shift


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=1000)
    parser.add_argument("--shifts", type=int, default=1000)
    args = parser.parse_args()
    field = Floor(*load_layout())
    began = time.perf_counter()
    bad = 0
    for agvs in (1, 2, 3):
        for start in ("sw", "ne"):
            times = []
            for boxes in arrangements(3):
                r = run_round(3, boxes, agvs, start=start, floor=field)
                bad += bool(r.collisions or r.deadlocks or r.part_errors or not r.finished)
                times.append(r.time_s)
            print(f"round 3, {agvs} AGV(s), start {start}: mean {statistics.mean(times):.1f} s,"
                  f" max {max(times):.1f} s")
    print(f"rounds with an overlap, deadlock, part error or unfinished: {bad}")
    rng = np.random.default_rng(1)
    bad = 0
    for k in range(args.rounds):
        delay = (DelayConfig("exponential", s=float(rng.uniform(0, 8))) if k % 2 else
                 DelayConfig("uniform", low_s=0.0, high_s=float(rng.uniform(0, 15))))
        r = run_round(3, None, int(rng.integers(2, 6)), str(rng.choice(["sw", "ne"])), "2019",
                      int(rng.integers(2**31)), dispatch=("nearest", "in-order")[k % 4 < 2],
                      delay=delay, floor=field)
        bad += bool(r.collisions or r.deadlocks or r.part_errors or not r.finished)
    print(f"{args.rounds} random rounds with machine delays: {bad} with an overlap, deadlock, "
          "part error or unfinished")
    grid = Floor(*load_layout("factory_grid.yaml"))
    rng = np.random.default_rng(0)
    counts = {"overlaps": 0, "deadlocks": 0, "part errors": 0}
    for k in range(args.shifts):
        r = run_shift(agvs=int(rng.integers(2, 21)), hours=float(rng.uniform(5, 60)) / 60,
                      seed=int(rng.integers(2**31)), start=str(rng.choice(["sw", "ne"])),
                      floor=grid)
        counts["overlaps"] += r.collisions > 0
        counts["deadlocks"] += r.deadlocks > 0
        counts["part errors"] += bool(r.part_errors)
        if (k + 1) % 50 == 0:
            print(f"  {k + 1}/{args.shifts} shifts", file=sys.stderr, flush=True)
    print(f"{args.shifts} random shifts: " + ", ".join(f"{v} with {n}" for n, v in counts.items()))
    print(f"{time.perf_counter() - began:.0f} s")


if __name__ == "__main__":
    main()
