"""A parameter sweep from Python: factory shifts over the fleet size, resumable.

    python examples/05_sweep_from_python.py

`sweep` runs `run_shift` for every AGV count, twice each (repeat r of every count gets the same
seed), into a result folder that `factory-sim report` can summarise. Called again on the same
folder it runs nothing: every run is stored already.
"""

import tempfile
from statistics import mean

import factory_sim as fs


def main() -> None:
    shifts = {"grid": {"agvs": [1, 2, 4]}, "fixed": {"hours": 0.25}, "repeats": 2, "seed": 7}
    done = []   # progress(done, total): the runs stored, before any runs and after each
    with tempfile.TemporaryDirectory() as store:
        rows = fs.sweep(fs.run_shift, **shifts, store=store)
        again = fs.sweep(fs.run_shift, **shifts, store=store,
                         progress=lambda n, total: done.append(n))
    print(f"{'agvs':>4}  {'seed':>10}  {'delivered':>9}  {'parts/h':>7}")
    for row in rows:
        print(f"{row['agvs']:>4}  {row['seed']:>10}  {row['delivered']:>9}  "
              f"{row['throughput_per_h']:>7.1f}")
    by_fleet = {n: mean(r["throughput_per_h"] for r in rows if r["agvs"] == n) for n in (1, 4)}
    print(f"4 AGVs deliver {by_fleet[4] / by_fleet[1]:.1f} times what 1 does")
    print(f"the second sweep found {done[0]} of {len(rows)} runs stored and ran {len(done) - 1}")
    assert again == rows and len(rows) == 6 and done == [6]
    assert all(r["collisions"] == 0 for r in rows)


if __name__ == "__main__":
    main()
