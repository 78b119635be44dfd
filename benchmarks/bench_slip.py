"""What-if: how often the firmware finishes round 3 as the wheels slip more.

    python benchmarks/bench_slip.py [--seeds 40] [--slips 0,2,5,10] [--mismatch 0] [--workers 2]

Each seed draws a round-3 arrangement (as `factory-sim round 3 --seed N` does) and the slip of
each wheel at every 40 ms step; the host build of the firmware drives the kit robot through
the round (made on first use, as `round --firmware host` makes it); `--mismatch` makes the
right motor that much faster. Prints a Markdown table: per slip, the rounds finished with the
maximum score, the mean score, and the mean time of the finished rounds.
"""

from __future__ import annotations

import argparse
import statistics
from concurrent.futures import ProcessPoolExecutor

from factory_sim.hil.builds import firmware_command
from factory_sim.hil.kit_robot import WheelErrors
from factory_sim.hil.round_loop import run_hil_round


def one(job):
    command, slip_pct, mismatch_pct, seed = job
    errors = WheelErrors(slip=slip_pct / 100, mismatch=mismatch_pct / 100)
    r = run_hil_round(command, 3, None, seed=seed, errors=errors)
    return slip_pct, r.score == r.max_score and r.finished, r.score, r.max_score, r.time_s


def table(results, slips) -> str:
    rows = ["| wheel slip | rounds | finished, max score | completion | mean score | "
            "mean time finished |", "| --- | --- | --- | --- | --- | --- |"]
    for slip in slips:
        runs = [r for r in results if r[0] == slip]
        done = [r for r in runs if r[1]]
        mean_time = f"{statistics.mean(r[4] for r in done):.1f} s" if done else "-"
        rows.append(f"| {slip:g} % | {len(runs)} | {len(done)} | "
                    f"{100 * len(done) / len(runs):.0f} % | "
                    f"{statistics.mean(r[2] for r in runs):.2f} / {runs[0][3]} | {mean_time} |")
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=40)
    ap.add_argument("--slips", default="0,2,5,10", help="percentages, comma-separated")
    ap.add_argument("--mismatch", type=float, default=0.0, help="percent")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    slips = [float(s) for s in args.slips.split(",")]
    command = firmware_command("host", "sw")
    jobs = [(command, slip, args.mismatch, seed) for slip in slips for seed in range(args.seeds)]
    with ProcessPoolExecutor(args.workers) as ex:
        results = list(ex.map(one, jobs))
    print(table(results, slips))


if __name__ == "__main__":
    main()
