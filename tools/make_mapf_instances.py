"""Write the MAPF benchmark instances of benchmarks/mapf/ in MovingAI format.

    python tools/make_mapf_instances.py [--seed 1] [--out benchmarks/mapf]

Two maps, as the field benchmarks its solvers on: a 161 x 63 warehouse of 10 x 2 shelves with
2-cell aisles (the shape of the issue's target instances), and a 32 x 32 map with 20 % of its
cells blocked at random. Each gets a scenario of random distinct starts and distinct goals on
its largest connected region, the same for the same seed. The optimal length column is the
4-connected distance (MovingAI's own scenarios give the octile one).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from factory_sim.mapf.grid import GridGraph

WAREHOUSE = {"width": 161, "height": 63, "shelf": (10, 2), "aisle": 2, "shelves": (12, 14)}
RANDOM = {"size": 32, "blocked": 0.20}


def warehouse() -> np.ndarray:
    """free[y, x] of the warehouse: the shelf grid centred, free margins round it."""
    w, h = WAREHOUSE["width"], WAREHOUSE["height"]
    (sw, sh), aisle, (nx, ny) = WAREHOUSE["shelf"], WAREHOUSE["aisle"], WAREHOUSE["shelves"]
    free = np.ones((h, w), dtype=bool)
    x0 = (w - (nx * sw + (nx - 1) * aisle)) // 2
    y0 = (h - (ny * sh + (ny - 1) * aisle)) // 2
    for i in range(nx):
        for j in range(ny):
            x, y = x0 + i * (sw + aisle), y0 + j * (sh + aisle)
            free[y:y + sh, x:x + sw] = False
    return free


def random_map(rng: np.random.Generator) -> np.ndarray:
    n = RANDOM["size"]
    free = np.ones(n * n, dtype=bool)
    free[rng.choice(n * n, round(RANDOM["blocked"] * n * n), replace=False)] = False
    return free.reshape(n, n)


def map_text(free: np.ndarray) -> str:
    rows = ["".join("." if f else "@" for f in row) for row in free]
    return "\n".join(["type octile", f"height {free.shape[0]}", f"width {free.shape[1]}",
                      "map", *rows]) + "\n"


def scenario_text(free: np.ndarray, map_name: str, agents: int,
                  rng: np.random.Generator) -> str:
    """`agents` lines of distinct starts and distinct goals on the largest connected region."""
    graph = GridGraph(free)
    labels = graph.component
    sizes = np.bincount(labels[free.ravel()])
    region = np.flatnonzero(free.ravel() & (labels == np.argmax(sizes)))
    starts = rng.choice(region, agents, replace=False).tolist()
    goals = rng.choice(region, agents, replace=False).tolist()
    rows = graph.distance_rows(goals)
    h, w = free.shape
    lines = ["version 1"]
    for s, g in zip(starts, goals, strict=True):
        d = rows[g][s]
        lines.append("\t".join(map(str, (d // 4, map_name, w, h, s % w, s // w, g % w, g // w,
                                         f"{d:.8f}"))))
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default=str(Path(__file__).parents[1] / "benchmarks" / "mapf"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    for name, free, agents in (("warehouse-161-63", warehouse(), 1000),
                               ("random-32-32-20", random_map(rng), 400)):
        (out / f"{name}.map").write_text(map_text(free))
        scen = out / f"{name}-random-{args.seed}.scen"
        scen.write_text(scenario_text(free, f"{name}.map", agents, rng))
        print(f"wrote {out / name}.map ({free.shape[1]} x {free.shape[0]}, {free.sum()} free) "
              f"and {scen} ({agents} agents)")


if __name__ == "__main__":
    main()
