# Round 3 with one, two or three AGVs from both start areas, on 20 arrangements drawn from the
# seeds (each repeat has its own seed, so its own arrangement): what does a second AGV buy a
# competition team, and does the start area matter?
name: round3_fleet
kind: round
seed: 7
repeats: 20
fixed:
  round: 3
  rules: "2019"
grid:
  agvs: [1, 2, 3]
  start: [sw, ne]
