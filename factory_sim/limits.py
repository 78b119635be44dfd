"""The largest runs the simulator accepts: beyond these a run is almost surely a typo."""

MAX_AGVS = 200          # beyond this a run takes minutes and no shipped floor has room
MAX_HOURS = 168.0       # a week of shifts
MAX_STUDY_RUNS = 250_000  # runs of one study: planning them takes ~0.4 GB and seconds
