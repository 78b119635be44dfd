"""The largest runs the simulator accepts: beyond these a run is almost surely a typo."""

MAX_AGVS = 200          # beyond this a run takes minutes and no shipped floor has room
MAX_HOURS = 168.0       # a week of shifts
