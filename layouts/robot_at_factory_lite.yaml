# Robot@Factory Lite, the 2019 printed field (30 mm lines, half lines at y = +/-0.15).
#
# Frame: metres, origin at the centre of the printed sheet, x east, y north.
# Sources, tagged on every number below:
#   [svg]    line centrelines of the printed track SVG (the 2023 file; the 2019 print has the same
#            geometry with 30 mm instead of 24 mm lines, and the half lines introduced in January 2019)
#   [simtwo] the SimTwo Robot@Factory Lite scenes (part poses, machine places of the 2022 script)
#   [rules]  the rule PDFs 2019-2022 (sheet, line width, start-area figure, measured)
#   [derived] computed from the numbers above; the derivation is given beside it
name: Robot@Factory Lite 2019
sheet_m: [1.682, 1.190]          # two A0 sheets [rules]
line_width_m: 0.030              # 2019-2022 lines [rules]
# Where the robot stops when its microswitch touches a part: half the part depth (60 mm / 2)
# plus the kit's tool offset (microswitch 0.08 m ahead of the axle) [derived].
dock_standoff_m: 0.110
robot: raf_lite_agv.yaml  # the kit AGV drives here unless a round is told another robot

lines:                           # centrelines [svg]
  - {name: north, points: [[-0.740, 0.364], [0.739, 0.364]]}
  - {name: south, points: [[-0.740, -0.364], [0.739, -0.364]]}
  - {name: west, points: [[-0.740, -0.364], [-0.740, 0.364]]}
  - {name: east, points: [[0.739, -0.364], [0.739, 0.364]]}
  - {name: centre_vertical, points: [[0.0, -0.364], [0.0, 0.364]]}
  - {name: centre_horizontal, points: [[-0.740, 0.0], [0.739, 0.0]]}
  - {name: half_east, points: [[0.0, 0.150], [0.739, 0.150]]}       # east half only since 2019
  - {name: half_west, points: [[-0.740, -0.150], [0.0, -0.150]]}    # west half only since 2019
  # Warehouse stubs run from the rectangle to the sheet edge. The SVG starts them at |y| = 0.369;
  # they are joined to the rectangle's centreline (|y| = 0.364) so the graph is connected.
  - {name: in_stub_1, points: [[-0.740, 0.364], [-0.740, 0.595]]}
  - {name: in_stub_2, points: [[-0.590, 0.364], [-0.590, 0.595]]}
  - {name: in_stub_3, points: [[-0.440, 0.364], [-0.440, 0.595]]}
  - {name: in_stub_4, points: [[-0.290, 0.364], [-0.290, 0.595]]}
  - {name: out_stub_1, points: [[0.289, -0.364], [0.289, -0.595]]}
  - {name: out_stub_2, points: [[0.439, -0.364], [0.439, -0.595]]}
  - {name: out_stub_3, points: [[0.589, -0.364], [0.589, -0.595]]}
  - {name: out_stub_4, points: [[0.739, -0.364], [0.739, -0.595]]}

# A place is where a part sits; `approach` is the heading of a robot docking there.
# Slots follow the stubs [svg] (SimTwo puts them 15-20 mm further in) at the warehouse
# depth of the SimTwo part poses, |y| = 0.595 [simtwo].
places:
  - {name: in1, kind: incoming, part_at: [-0.740, 0.595], approach: north}
  - {name: in2, kind: incoming, part_at: [-0.590, 0.595], approach: north}
  - {name: in3, kind: incoming, part_at: [-0.440, 0.595], approach: north}
  - {name: in4, kind: incoming, part_at: [-0.290, 0.595], approach: north}
  - {name: out1, kind: outgoing, part_at: [0.289, -0.595], approach: south}
  - {name: out2, kind: outgoing, part_at: [0.439, -0.595], approach: south}
  - {name: out3, kind: outgoing, part_at: [0.589, -0.595], approach: south}
  - {name: out4, kind: outgoing, part_at: [0.739, -0.595], approach: south}
  # Machine places of the 2022 SimTwo control script [simtwo]: input on the west side, output on
  # the east side of each machine; each machine has two lanes.
  - {name: a1_in, kind: machine_input, part_at: [-0.405, 0.0], approach: east}
  - {name: a1_out, kind: machine_output, part_at: [-0.315, 0.0], approach: west}
  - {name: a2_in, kind: machine_input, part_at: [-0.405, -0.150], approach: east}
  - {name: a2_out, kind: machine_output, part_at: [-0.315, -0.150], approach: west}
  - {name: b1_in, kind: machine_input, part_at: [0.315, 0.150], approach: east}
  - {name: b1_out, kind: machine_output, part_at: [0.405, 0.150], approach: west}
  - {name: b2_in, kind: machine_input, part_at: [0.315, 0.0], approach: east}
  - {name: b2_out, kind: machine_output, part_at: [0.405, 0.0], approach: west}

# The rules' "four machines" are the kit's two machines with two lanes each.
machines:
  - {name: A1, type: A, input: a1_in, output: a1_out}
  - {name: A2, type: A, input: a2_in, output: a2_out}
  - {name: B1, type: B, input: b1_in, output: b1_out}
  - {name: B2, type: B, input: b2_in, output: b2_out}

# No processing delay was ever published; SimTwo processes instantly [simtwo].
processing: {kind: fixed, s: 0.0}

# Walls as axis-aligned boxes (20 mm thick). Guide lines that cross a wall are cut there.
walls:
  - {name: machine_a_core, min: [-0.370, -0.235], max: [-0.350, 0.085]}     # [svg]
  - {name: machine_a_fin_1, min: [-0.441, 0.065], max: [-0.282, 0.085]}     # [svg]
  - {name: machine_a_fin_2, min: [-0.441, -0.085], max: [-0.282, -0.065]}   # [svg]
  - {name: machine_a_fin_3, min: [-0.441, -0.235], max: [-0.282, -0.215]}   # [svg]
  - {name: machine_b_core, min: [0.358, -0.085], max: [0.378, 0.235]}       # [svg]
  - {name: machine_b_fin_1, min: [0.288, 0.215], max: [0.448, 0.235]}       # [svg]
  - {name: machine_b_fin_2, min: [0.288, 0.065], max: [0.448, 0.085]}       # [svg]
  - {name: machine_b_fin_3, min: [0.288, -0.085], max: [0.448, -0.065]}     # [svg]
  # Warehouses: 0.62 m back wall behind the parts, five 75 mm fins at 0.15 m pitch between the
  # slots [svg, rules]; centred on the stubs' mean x, back face at |y| = 0.595 + 0.030 [derived].
  - {name: incoming_back, min: [-0.825, 0.625], max: [-0.205, 0.645]}
  - {name: incoming_fin_1, min: [-0.825, 0.550], max: [-0.805, 0.625]}
  - {name: incoming_fin_2, min: [-0.675, 0.550], max: [-0.655, 0.625]}
  - {name: incoming_fin_3, min: [-0.525, 0.550], max: [-0.505, 0.625]}
  - {name: incoming_fin_4, min: [-0.375, 0.550], max: [-0.355, 0.625]}
  - {name: incoming_fin_5, min: [-0.225, 0.550], max: [-0.205, 0.625]}
  - {name: outgoing_back, min: [0.204, -0.645], max: [0.824, -0.625]}
  - {name: outgoing_fin_1, min: [0.204, -0.625], max: [0.224, -0.550]}
  - {name: outgoing_fin_2, min: [0.354, -0.625], max: [0.374, -0.550]}
  - {name: outgoing_fin_3, min: [0.504, -0.625], max: [0.524, -0.550]}
  - {name: outgoing_fin_4, min: [0.654, -0.625], max: [0.674, -0.550]}
  - {name: outgoing_fin_5, min: [0.804, -0.625], max: [0.824, -0.550]}

# Start areas: the 2019-2022 figure's ~0.19 m square on the rectangle's SW corner [rules, measured];
# the robot stands on the west line at the SimTwo start depth, heading north [simtwo]. The NE start
# is the same square rotated 180 degrees about the origin [rules]. AGVs beyond the first wait
# off the field and enter through the start area one at a time.
starts:
  - {name: sw, at: [-0.740, -0.400], heading: north, area_min: [-0.836, -0.459], area_max: [-0.646, -0.269]}
  - {name: ne, at: [0.739, 0.400], heading: south, area_min: [0.646, 0.269], area_max: [0.836, 0.459]}
