"""The largest runs the simulator accepts: beyond these a run is almost surely a typo."""

MAX_AGVS = 200          # beyond this a run takes minutes and no shipped floor has room
MAX_HOURS = 168.0       # a week of shifts
#: the working route's waypoints (browser session, UDP controller): more than anyone clicks
MAX_ROUTE_WAYPOINTS = 200
#: metres of spline a route may cost to lay (robot.route.worst_span_m: legs x longest leg);
#: 5 km is ~60 MB and 0.1 s, and fits 200 waypoints anywhere on a 20 x 12 m floor
MAX_ROUTE_SPAN_M = 5000.0
#: cells of the gas field sent to a browser (0.1 m cells, coarser on a floor beyond 50 x 50 m):
#: about 10 MB to compute and 250 kB to send
MAX_FIELD_CELLS = 250_000
