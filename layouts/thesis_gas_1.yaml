# Thesis §6.4.1, gas search without obstacles (Figs. 6.20-6.21).
#
# From the thesis: the 10 x 10 m floor of its SimTwo scenes, no obstacles, the gas model's
# source at (8, 5), the robot starting near the origin, driving a user's working route until the
# reading crosses the threshold, then searching; after leaving the route it "keeps going upwards
# in the Y axis until the gradient becomes negative" (§6.4.2).
#
# Reconstructed (the figures give no numbers): the start (0.5, 0.5) heading east; the working
# route, a loop along the south of the floor towards the east wall and back by the north, so that
# it passes below the source; the leak starting 20 s into the run and the threshold of 30 on the
# 0-100 scale, crossed about 4.9 m from the source with the default plume (PlumeConfig: Eq. 4.14
# with D·t = 5 m²). The alarm comes on the route's eastward leg, so Eq. 4.15's first move (along
# the direction of travel) goes east, then the search turns north-west and up: the climb "upwards
# in the Y axis" straight from the route is thesis_gas_2's.
name: thesis gas search 1
notes: "§6.4.1, Fig. 6.21: no obstacles, leak at (8, 5), robot near the origin"
bounds_min: [0.0, 0.0]
bounds_max: [10.0, 10.0]
start: [0.5, 0.5]
start_heading_deg: 0.0
obstacles: []
route: [[3.0, 1.0], [6.0, 1.0], [8.5, 1.2], [9.2, 3.0], [9.0, 8.0], [6.0, 9.0], [2.0, 9.0],
        [1.0, 6.0], [1.0, 2.0]]
leak: [8.0, 5.0]
leak_time_s: 20.0
threshold: 30.0
