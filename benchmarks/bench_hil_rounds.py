"""Every round the rules allow, with the host build of the firmware in the loop and no slip.

    python benchmarks/bench_hil_rounds.py [--start sw|ne] [--workers 2] [--garble 0.01]

Plays round 1, the 15 arrangements of round 2 and the 81 of round 3 (the host build is made
on first use, as `round --firmware host` makes it) and prints how many finished with the
maximum score, the slowest round, and the rounds that did not. With `--garble`, that fraction
of the link's bytes is garbled each way (seeded by the round's place in the list), and each
round is also compared with its clean run.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor

from factory_sim.competition import arrangements
from factory_sim.hil.builds import firmware_command
from factory_sim.hil.link import SerialNoise
from factory_sim.hil.round_loop import run_hil_round


def one(job):
    command, round_no, boxes, start, garble, seed = job
    r = run_hil_round(command, round_no, boxes, start,
                      noise=SerialNoise(garble, seed) if garble else None)
    same = not garble or r.track == run_hil_round(command, round_no, boxes, start).track
    return (round_no, boxes, r.score == r.max_score and r.finished and not r.part_errors,
            r.time_s, same, r.firmware)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--start", default="sw")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--garble", type=float, default=0.0, help="fraction of bytes garbled")
    args = ap.parse_args()
    command = firmware_command("host", args.start)
    jobs = [(command, n, b, args.start, args.garble, i)
            for i, (n, b) in enumerate((n, b) for n in (1, 2, 3) for b in arrangements(n))]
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
    if args.garble:
        fw = [r[5] for r in results]
        print(f"garbled {100 * args.garble:g} % of bytes: {sum(r[4] for r in results)} of "
              f"{len(results)} rounds drove the clean round's track; frames dropped "
              f"{sum(f['frames_dropped'] for f in fw)} by the simulator and "
              f"{sum(f['frames_dropped_by_firmware'] for f in fw)} by the firmware, "
              f"{sum(f['resends'] for f in fw)} resent, {sum(f['timeouts'] for f in fw)} "
              f"timeouts, {sum(f['stale_replies'] for f in fw)} stale replies")
    print(f"{len(results)} rounds from start {args.start} in {wall:.0f} s wall time, "
          f"{args.workers} workers")


if __name__ == "__main__":
    main()
