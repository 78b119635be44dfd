"""Speed-up of a study on two worker processes over one, measured in one run on this machine.

    python benchmarks/bench_study.py [--runs 200] [--hours 2.0]

Runs the same study of `--runs` short shifts (4 AGVs on the factory grid, each run a different
seed, about 40 ms each) into a fresh result folder with one worker and then with two, the whole
`run_study` timed (worker start-up, hand-over and the result store included), and prints both
wall times and their ratio. Target: at least 1.8x on two cores. The main process's share (each
outcome handed over and committed) is fixed per run, so runs shorter than this lower the ratio
(1 h shifts, ~20 ms: about 1.77x) and the runs of real studies (0.1-3 s) raise it; so does
another program busy on the machine: run it on a quiet one.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from factory_sim.study import ResultStore, load_study, run_study

STUDY = """\
kind: shift
seed: 1
repeats: {runs}
fixed: {{agvs: 4, hours: {hours}, layout: factory_grid.yaml}}
"""


def timed_study(study, folder: Path, workers: int) -> float:
    start = time.perf_counter()
    with ResultStore(folder) as store:
        progress = run_study(study, store, workers=workers)
    elapsed = time.perf_counter() - start
    assert progress.ran == len(study.runs) and progress.failed == 0
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--hours", type=float, default=2.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.yaml"
        path.write_text(STUDY.format(runs=args.runs, hours=args.hours))
        study = load_study(path)
        one = timed_study(study, Path(tmp) / "one", 1)
        two = timed_study(study, Path(tmp) / "two", 2)
    print(f"{len(study.runs)} runs of a {args.hours:g} h shift with 4 AGVs "
          f"({os.cpu_count()} cores here)")
    print(f"  1 worker : {one:7.2f} s  ({one / len(study.runs) * 1000:.1f} ms per run)")
    print(f"  2 workers: {two:7.2f} s")
    print(f"  speed-up : {one / two:.2f}x   (target >= 1.8x)")


if __name__ == "__main__":
    main()
