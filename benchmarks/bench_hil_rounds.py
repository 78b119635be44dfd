"""Every round the rules allow, with the host build of the firmware in the loop and no slip.

    python benchmarks/bench_hil_rounds.py [--start sw|ne] [--workers 2]

Plays round 1, the 15 arrangements of round 2 and the 81 of round 3 (`make -C firmware host`,
or `make -C firmware hil-ne` for the NE start, first) and prints how many finished with the
maximum score, the slowest round, and the rounds that did not.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor

from factory_sim.competition import arrangements
from factory_sim.hil.builds import firmware_command
from factory_sim.hil.round_loop import run_hil_round


def one(job):
    command, round_no, boxes, start = job
    r = run_hil_round(command, round_no, boxes, start)
    return round_no, boxes, r.score == r.max_score and r.finished and not r.part_errors, r.time_s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--start", default="sw")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    command = firmware_command("host", args.start)
    jobs = [(command, n, b, args.start) for n in (1, 2, 3) for b in arrangements(n)]
    t0 = time.monotonic()
    with ProcessPoolExecutor(args.workers) as ex:
        results = list(ex.map(one, jobs))
    wall = time.monotonic() - t0
    for n in (1, 2, 3):
        mine = [r for r in results if r[0] == n]
        print(f"round {n}: {sum(r[2] for r in mine)} of {len(mine)} arrangements finished with "
              f"the maximum score; slowest {max(r[3] for r in mine):.1f} s")
    for r in results:
        if not r[2]:
            print(f"  not won: round {r[0]} {r[1]}")
    print(f"{len(results)} rounds from start {args.start} in {wall:.0f} s wall time, "
          f"{args.workers} workers")


if __name__ == "__main__":
    main()
