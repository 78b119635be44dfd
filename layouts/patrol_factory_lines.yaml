# The AGVs' guide lines of the patrol factory floor (layouts/patrol_factory.yaml): the same
# 20 x 12 m hall, lines along its aisles, incoming stubs on the west wall, outgoing on the east,
# machine A lanes into the three presses of the south row, machine B lanes into the three CNCs
# of the north row, parking bays off the south aisle. Reconstructed, not measured: a plausible
# hall for the AGV fleet that shares the patrol's clock. Warehouse and parking lanes leave
# 0.55 m between the aisle and the dock, more than the factory AGV's 0.5 m back-off.
name: patrol factory guide lines
sheet_m: [20.0, 12.0]
line_width_m: 0.05
dock_standoff_m: 0.6
processing: {kind: uniform, low_s: 20.0, high_s: 60.0}
supply: {refill_s: 45.0, clear_s: 45.0}
robot: factory_agv.yaml    # the AGV rounds and shifts drive here unless told another
lines:
  - {name: aisle_y1.2, points: [[1.2, 1.2], [18.8, 1.2]]}
  - {name: aisle_y6, points: [[1.2, 6], [18.8, 6]]}
  - {name: aisle_y10.8, points: [[1.2, 10.8], [18.8, 10.8]]}
  - {name: aisle_x1.2, points: [[1.2, 1.2], [1.2, 10.8]]}
  - {name: aisle_x7, points: [[7, 1.2], [7, 10.8]]}
  - {name: aisle_x12, points: [[12, 1.2], [12, 10.8]]}
  - {name: aisle_x18.8, points: [[18.8, 1.2], [18.8, 10.8]]}
  - {name: in_w1_lane, points: [[1.2, 2.2], [0.05, 2.2]]}
  - {name: in_w2_lane, points: [[1.2, 3], [0.05, 3]]}
  - {name: in_w3_lane, points: [[1.2, 3.8], [0.05, 3.8]]}
  - {name: in_w4_lane, points: [[1.2, 4.6], [0.05, 4.6]]}
  - {name: in_w5_lane, points: [[1.2, 7.4], [0.05, 7.4]]}
  - {name: in_w6_lane, points: [[1.2, 8.2], [0.05, 8.2]]}
  - {name: in_w7_lane, points: [[1.2, 9], [0.05, 9]]}
  - {name: in_w8_lane, points: [[1.2, 9.8], [0.05, 9.8]]}
  - {name: out_e1_lane, points: [[18.8, 2.2], [19.95, 2.2]]}
  - {name: out_e2_lane, points: [[18.8, 3], [19.95, 3]]}
  - {name: out_e3_lane, points: [[18.8, 3.8], [19.95, 3.8]]}
  - {name: out_e4_lane, points: [[18.8, 4.6], [19.95, 4.6]]}
  - {name: out_e5_lane, points: [[18.8, 7.4], [19.95, 7.4]]}
  - {name: out_e6_lane, points: [[18.8, 8.2], [19.95, 8.2]]}
  - {name: out_e7_lane, points: [[18.8, 9], [19.95, 9]]}
  - {name: out_e8_lane, points: [[18.8, 9.8], [19.95, 9.8]]}
  - {name: park1_lane, points: [[8.5, 1.2], [8.5, 0.2]]}
  - {name: park2_lane, points: [[9.5, 1.2], [9.5, 0.2]]}
  - {name: park3_lane, points: [[10.5, 1.2], [10.5, 0.2]]}
  - {name: park4_lane, points: [[13.5, 1.2], [13.5, 0.2]]}
  - {name: park5_lane, points: [[14.5, 1.2], [14.5, 0.2]]}
  - {name: park6_lane, points: [[15.5, 1.2], [15.5, 0.2]]}
  - {name: cell_a1, points: [[1.2, 3.65], [7, 3.65]]}
  - {name: cell_a2, points: [[7, 3.65], [12, 3.65]]}
  - {name: cell_a3, points: [[12, 3.65], [18.8, 3.65]]}
  - {name: cell_b1, points: [[1.2, 8.35], [7, 8.35]]}
  - {name: cell_b2, points: [[7, 8.35], [12, 8.35]]}
  - {name: cell_b3, points: [[12, 8.35], [18.8, 8.35]]}
places:
  - {name: in_w1, kind: incoming, part_at: [0.05, 2.2], approach: west}
  - {name: in_w2, kind: incoming, part_at: [0.05, 3], approach: west}
  - {name: in_w3, kind: incoming, part_at: [0.05, 3.8], approach: west}
  - {name: in_w4, kind: incoming, part_at: [0.05, 4.6], approach: west}
  - {name: in_w5, kind: incoming, part_at: [0.05, 7.4], approach: west}
  - {name: in_w6, kind: incoming, part_at: [0.05, 8.2], approach: west}
  - {name: in_w7, kind: incoming, part_at: [0.05, 9], approach: west}
  - {name: in_w8, kind: incoming, part_at: [0.05, 9.8], approach: west}
  - {name: out_e1, kind: outgoing, part_at: [19.95, 2.2], approach: east}
  - {name: out_e2, kind: outgoing, part_at: [19.95, 3], approach: east}
  - {name: out_e3, kind: outgoing, part_at: [19.95, 3.8], approach: east}
  - {name: out_e4, kind: outgoing, part_at: [19.95, 4.6], approach: east}
  - {name: out_e5, kind: outgoing, part_at: [19.95, 7.4], approach: east}
  - {name: out_e6, kind: outgoing, part_at: [19.95, 8.2], approach: east}
  - {name: out_e7, kind: outgoing, part_at: [19.95, 9], approach: east}
  - {name: out_e8, kind: outgoing, part_at: [19.95, 9.8], approach: east}
  - {name: park1, kind: parking, part_at: [8.5, 0.65], approach: south}
  - {name: park2, kind: parking, part_at: [9.5, 0.65], approach: south}
  - {name: park3, kind: parking, part_at: [10.5, 0.65], approach: south}
  - {name: park4, kind: parking, part_at: [13.5, 0.65], approach: south}
  - {name: park5, kind: parking, part_at: [14.5, 0.65], approach: south}
  - {name: park6, kind: parking, part_at: [15.5, 0.65], approach: south}
  - {name: a1_in, kind: machine_input, part_at: [3.55, 3.65], approach: east}
  - {name: a1_out, kind: machine_output, part_at: [4.95, 3.65], approach: west}
  - {name: a2_in, kind: machine_input, part_at: [8.8, 3.65], approach: east}
  - {name: a2_out, kind: machine_output, part_at: [10.2, 3.65], approach: west}
  - {name: a3_in, kind: machine_input, part_at: [14.55, 3.65], approach: east}
  - {name: a3_out, kind: machine_output, part_at: [15.95, 3.65], approach: west}
  - {name: b1_in, kind: machine_input, part_at: [3.55, 8.35], approach: east}
  - {name: b1_out, kind: machine_output, part_at: [4.95, 8.35], approach: west}
  - {name: b2_in, kind: machine_input, part_at: [8.8, 8.35], approach: east}
  - {name: b2_out, kind: machine_output, part_at: [10.2, 8.35], approach: west}
  - {name: b3_in, kind: machine_input, part_at: [14.55, 8.35], approach: east}
  - {name: b3_out, kind: machine_output, part_at: [15.95, 8.35], approach: west}
machines:
  - {name: A1, type: A, input: a1_in, output: a1_out}
  - {name: A2, type: A, input: a2_in, output: a2_out}
  - {name: A3, type: A, input: a3_in, output: a3_out}
  - {name: B1, type: B, input: b1_in, output: b1_out}
  - {name: B2, type: B, input: b2_in, output: b2_out}
  - {name: B3, type: B, input: b3_in, output: b3_out}
walls:
  - {name: machine_a1, min: [3.85, 2.85], max: [4.65, 4.45]}
  - {name: machine_a2, min: [9.1, 2.85], max: [9.9, 4.45]}
  - {name: machine_a3, min: [14.85, 2.85], max: [15.65, 4.45]}
  - {name: machine_b1, min: [3.85, 7.55], max: [4.65, 9.15]}
  - {name: machine_b2, min: [9.1, 7.55], max: [9.9, 9.15]}
  - {name: machine_b3, min: [14.85, 7.55], max: [15.65, 9.15]}
starts:
  - {name: sw, at: [1.2, 0.3], heading: north, area_min: [0.8, 0.0], area_max: [1.6, 0.7]}
  - {name: ne, at: [18.8, 11.7], heading: south, area_min: [18.4, 11.3], area_max: [19.2, 12.0]}
