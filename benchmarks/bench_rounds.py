"""Speed of competition rounds against bare simpy, measured in one run on this machine.

    python benchmarks/bench_rounds.py [--rounds 1000]

Prints single-AGV rounds per second (the full `run_round`, scoring and audit included), the
model's simulation events per second, and the same number of timeouts in a bare simpy process,
so the ratio is independent of the machine. Targets: >= 500 rounds/s on one core; the model's
cost per event at most 2x bare simpy's.
"""

from __future__ import annotations

import argparse
import time

import simpy

from factory_sim import run_round
from factory_sim.competition import ROUND_TYPES, arrangements
from factory_sim.config.shipped import load_agv, load_layout
from factory_sim.fleet.model import FloorModel
from factory_sim.floor import Floor
from factory_sim.parts import parse_boxes


class CountingEnvironment(simpy.Environment):
    """A simpy clock that counts the events it processes and keeps, per process, the delays of
    the timeouts it asks for (to replay the model's own pattern of events in bare simpy)."""

    def __init__(self):
        super().__init__()
        self.steps = 0
        self.delays: dict[int, list[float]] = {}

    def step(self):
        self.steps += 1
        super().step()

    def timeout(self, delay, value=None):
        self.delays.setdefault(id(self.active_process), []).append(delay)
        return super().timeout(delay, value)


def best_of(repeats, *fns):
    """The best CPU time of each function, measured interleaved so machine noise hits all alike;
    CPU time, not wall time, so that other programs running on the machine do not count."""
    best = [float("inf")] * len(fns)
    for _ in range(repeats):
        for k, fn in enumerate(fns):
            t = time.process_time()
            fn()
            best[k] = min(best[k], time.process_time() - t)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=7)
    n = parser.parse_args().rounds
    repeats = parser.parse_args().repeats
    layout, source = load_layout()
    floor, agv = Floor(layout, source), load_agv()
    boxes = [arrangements(3)[i % 81] for i in range(n)]
    incoming = [p.name for p in floor.places_of_kind("incoming")]
    parts = [tuple(zip(incoming, parse_boxes(b), strict=True)) for b in boxes]

    def full_rounds():
        for i, b in enumerate(boxes):
            run_round(3, b, 1, seed=i, floor=floor)

    patterns = []   # per round, the timeout delays of each of its processes

    def simulate(count=False):
        """The simulation as `run_round` sets it up, without its checks, scoring and audit."""
        total = 0
        for i, placed in enumerate(parts):
            env = CountingEnvironment() if count else simpy.Environment()
            run = FloorModel(floor, 1, agv, "sw", seed=i, part_types=ROUND_TYPES[3], env=env)
            for place, ptype in placed:
                run.plant.add_part(ptype, place)
            run.run_until(env.event(), 600.0)
            if count:
                total += env.steps
                patterns.append(list(env.delays.values()))
        return total

    events = simulate(count=True)

    def replay():
        """The model's own processes and timeouts, with none of its work between them: what
        simpy alone costs for this pattern of events, the floor under the model's cost."""
        def proc(env, delays):
            for delay in delays:
                yield env.timeout(delay)
        for pattern in patterns:
            env = simpy.Environment()
            for delays in pattern:
                env.process(proc(env, delays))
            env.run(until=600.0)

    def bare():
        per_round = events // n
        for _ in range(n):
            env = simpy.Environment()

            def proc(env=env):
                for _ in range(per_round):
                    yield env.timeout(1.0)
            env.process(proc())
            env.run()

    full_rounds()   # warm the route caches
    t_full, t_sim, t_bare, t_replay = best_of(repeats, full_rounds, simulate, bare, replay)
    per = {name: t / events * 1e6 for name, t in
           (("bare", t_bare), ("sim", t_sim), ("full", t_full), ("replay", t_replay))}
    print(f"single-AGV round-3 rounds, {n} arrangements, best of {repeats}")
    print(f"  rounds per second (run_round, scored and audited): {n / t_full:10.0f}"
          f"   target >= 500")
    print(f"  simulation events per round:                       {events / n:10.1f}")
    print(f"  events per second, bare simpy timeouts:            {events / t_bare:10.0f}"
          f"   {per['bare']:.2f} us/event")
    print(f"  events per second, the model's timeouts replayed:  {events / t_replay:10.0f}"
          f"   {per['replay']:.2f} us/event  (simpy alone for the model's pattern)")
    print(f"  events per second, model simulation:               {events / t_sim:10.0f}"
          f"   {per['sim']:.2f} us/event")
    print(f"  events per second, run_round:                      {events / t_full:10.0f}"
          f"   {per['full']:.2f} us/event")
    print(f"  the model's own work per event: simulation {per['sim'] - per['replay']:.2f} us, "
          f"run_round {per['full'] - per['replay']:.2f} us   (2x leaves "
          f"{2 * per['bare'] - per['replay']:.2f} us)")
    print(f"  cost per event vs bare simpy: simulation {per['sim'] / per['bare']:.2f}x, "
          f"run_round {per['full'] / per['bare']:.2f}x   target <= 2x")


if __name__ == "__main__":
    main()
