# How fast does a patrol route notice a leak anywhere on the floor, and does the search then find
# it? Fifteen leak positions in the aisles and between the machines of the patrol factory floor,
# for two working routes: the default figure of eight through every aisle, and a loop round the
# outside only. The report draws a heat map of the detection delay and the search success.
name: leak_coverage
kind: patrol
description: detection delay and search success over leak positions, for two patrol routes
seed: 11
repeats: 1
routes:
  figure_of_eight: [[4.0, 1.2], [10.0, 1.2], [16.0, 1.2], [18.6, 1.4], [18.8, 3.5], [18.6, 5.8],
                    [16.0, 6.0], [12.0, 6.0], [7.0, 6.0], [3.0, 6.0], [1.3, 6.2], [1.2, 8.5],
                    [1.4, 10.7], [4.0, 10.8], [10.0, 10.8], [16.0, 10.8], [18.7, 10.6],
                    [18.8, 8.5], [18.6, 6.3], [16.0, 6.1], [12.0, 6.0], [7.0, 6.0], [3.0, 6.0],
                    [1.3, 5.8], [1.2, 3.5]]
  outer_loop: [[10.0, 1.2], [18.6, 1.4], [18.8, 6.0], [18.7, 10.6], [10.0, 10.8], [1.4, 10.7],
               [1.2, 6.0], [1.2, 3.5]]
fixed:
  layout: patrol_factory.yaml
  leak_time: 20
  max_time: 300
  # no `search:`: the runs search with the default strategy (DEFAULT_STRATEGY in
  # factory_sim/search/__init__.py), as `factory-sim patrol` does
grid:
  route: [figure_of_eight, outer_loop]
  leak: [[1.5, 1.2], [7.0, 1.2], [12.0, 1.2], [18.5, 1.2],
         [1.5, 6.0], [7.0, 6.0], [12.0, 6.0], [18.5, 6.0],
         [1.5, 10.8], [7.0, 10.8], [12.0, 10.8], [18.5, 10.8],
         [7.0, 3.6], [12.0, 8.4], [15.0, 6.0]]
