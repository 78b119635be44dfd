# Which search strategy and threshold find the source fastest, and how much sensor noise can
# they take? The three strategies at three thresholds and three noise levels (a factor on every gas
# sensor's noise), each on the same four leak positions drawn over the free floor of the thesis'
# second gas scene, which has obstacles between the route and the leaks.
name: search_strategies
kind: patrol
description: success, search time and path length per strategy, threshold and sensor noise
seed: 5
repeats: 1
fixed:
  layout: thesis_gas_2.yaml
  leak_time: 10
  max_time: 300
grid:
  search: [thesis, gradient, plume_fit]
  threshold: [20, 30, 40]
  noise_scale: [0.5, 1.0, 2.0]
samples:
  count: 4
  leak: free_floor
