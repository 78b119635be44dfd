# Thesis §6.4.2, second scenario: gas search with obstacle avoidance (Figs. 6.23-6.24).
#
# From the thesis' text: the 10 x 10 m floor, the gas source at (2.5, 7), the robot starting at
# (7.5, 0.5), obstacles in the scene that the robot does not know in advance, targets the
# planner cannot reach replaced by the nearest reachable point, no collisions, and after leaving
# the route the robot "keeps going upwards in the Y axis until the gradient becomes negative".
#
# Read from the figures: nothing measurable. The text we have carries no image, so Figs.
# 6.23-6.24 give no positions or sizes; everything below but the source, floor and start is
# chosen.
#
# Chosen: the start heading north and a working route north along x = 7, then west along the
# north of the floor and back by the west and the south, so that the alarm comes while the
# robot drives up the Y axis and the search goes on up it, as the text says. Three obstacles:
# a wall along y = 4 south of the source, and two blocks beside the way from the alarm to the
# source (north-east and south-east of it), close enough that the search's diagonal legs land
# next to or behind them and the planner takes it round. An earlier layout (a wall along y = 4,
# a block at (6-7, 6-7), a wall at x = 4) let the search pass at 0.38 m or more from every
# obstacle with no replan over six seeds: it did not meet them. None lies straight across the way
# (Eq. 4.15 cannot pass a wall across its heading: it circles the best point on the near side).
# The leak starting 20 s into the run and the threshold of 30 (as thesis_gas_1.yaml).
name: thesis gas search 2
notes: "§6.4.2, Fig. 6.24: obstacles, leak at (2.5, 7), robot at (7.5, 0.5)"
bounds_min: [0.0, 0.0]
bounds_max: [10.0, 10.0]
start: [7.5, 0.5]
start_heading_deg: 90.0
obstacles:
  - {name: wall_mid, min: [1.5, 3.8], max: [5.5, 4.2]}
  - {name: block_n, min: [5.4, 7.5], max: [6.0, 8.1]}
  - {name: block_s, min: [4.4, 6.0], max: [5.0, 6.6]}
route: [[7.0, 2.0], [7.0, 5.0], [7.0, 8.0], [6.0, 9.2], [4.0, 9.3], [2.0, 9.3], [1.0, 8.0],
        [1.0, 5.0], [0.9, 2.5], [3.0, 1.0], [6.0, 0.8]]
leak: [2.5, 7.0]
leak_time_s: 20.0
threshold: 30.0
