# How many AGVs does the factory grid need? An 8-hour shift with 1 to 20 AGVs, three repeats
# each: throughput, utilisation and waiting per AGV, and the fleet size after which another AGV
# stops paying (`factory-sim report` marks it).
name: agv_count
kind: shift
description: throughput, utilisation and waiting against fleet size on the factory grid
seed: 2026
repeats: 3
fixed:
  layout: factory_grid.yaml
  hours: 8
grid:
  agvs: {from: 1, to: 20}
