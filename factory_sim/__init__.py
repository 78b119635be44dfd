"""factory-sim: a discrete-event simulator of factory robot fleets.

The floor level as a model to build, step and watch (`FloorModel`, `AgvSpec`,
`DataCollector`), the runs the `factory-sim` command makes (`run_round`, `run_shift`,
`run_patrol`), floors, the loaders of the shipped files, and `sweep` over any of them.

Names are imported when first used: the AMR's modules take most of a second to import, and a
competition round should not wait for them.
"""

from importlib import import_module

_HOMES = {
    "AgvSpec": "factory_sim.fleet.model", "DataCollector": "factory_sim.fleet.model",
    "FloorModel": "factory_sim.fleet.model", "FloorResult": "factory_sim.fleet.model",
    "FactorySimError": "factory_sim.errors", "Floor": "factory_sim.floor",
    "PartType": "factory_sim.parts", "RoundResult": "factory_sim.competition",
    "run_round": "factory_sim.competition", "ShiftResult": "factory_sim.shift",
    "run_shift": "factory_sim.shift", "run_patrol": "factory_sim.missions.patrol",
    "PatrolModel": "factory_sim.missions.patrol", "PatrolResult": "factory_sim.missions.patrol",
    "load_agv": "factory_sim.config.shipped", "load_amr": "factory_sim.config.shipped",
    "load_layout": "factory_sim.config.shipped", "load_scenario": "factory_sim.config.shipped",
    "sweep": "factory_sim.study",
}
__all__ = sorted(_HOMES)
__version__ = "0.1.0"


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module 'factory_sim' has no attribute {name!r}")
    value = getattr(import_module(_HOMES[name]), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted([*globals(), *_HOMES])
