"""A gas source search strategy of one's own, registered by name and used in a patrol.

    python examples/03_custom_search_strategy.py

A compass search: from the best sample so far, probe the four compass points at a distance
that halves whenever no probe improves on it, and declare the source at the best sample once
the distance is below 0.25 m.
"""

import numpy as np

import factory_sim as fs
from factory_sim.search import register


@register("compass")
class CompassSearch:
    def __init__(self, rng: np.random.Generator, *, step_m: float = 1.0, stop_m: float = 0.25):
        self.step_m, self.stop_m = step_m, stop_m
        self.found, self.estimate = False, None

    def start(self, position_xy, reading, t):
        self.best, self.best_z = tuple(position_xy), reading
        self.improved, self.probes = False, self._probes()
        return self.probes.pop()

    def next_target(self, position_xy, reading, t):
        if reading > self.best_z:
            self.best, self.best_z, self.improved = tuple(position_xy), reading, True
        if not self.probes:   # a round of four probes is over
            if not self.improved:
                self.step_m /= 2
            if self.step_m < self.stop_m:
                self.found, self.estimate = True, self.best
                return None
            self.improved, self.probes = False, self._probes()
        return self.probes.pop()

    def _probes(self):
        x, y = self.best
        s = self.step_m
        return [(x + s, y), (x, y + s), (x - s, y), (x, y - s)]


def main() -> None:
    scenario, source = fs.load_scenario("thesis_gas_1.yaml")
    result = fs.run_patrol(scenario, fs.load_amr(), leak=(8.0, 5.0), leak_time_s=20.0,
                           threshold=30.0, search="compass", seed=3, source=source)
    print(f"compass: detected {result.detected}, declared {result.found}, "
          f"{result.source_error_m:.2f} m from the leak, collisions {result.collisions}")
    assert result.detected and result.strategy == "compass"


if __name__ == "__main__":
    main()
