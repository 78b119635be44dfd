# The thesis' real test (§6.6, Fig. 6.26): the real robot on a working route in a 2 x 2 m area
# framed by the four Pozyx anchors, driving on its UWB + odometry Kalman filter estimate.
# [§6.6] "the four fixed anchors were placed to form a 2 x 2 m inertial basis"; "this space for
# testing was small (4 m^2)". The waypoints of Fig. 6.26 are not given in numbers [chosen: a
# loop 1.2 m across, 0.4 m from the edges, which the 0.28 x 0.35 m robot's 0.22 m half-diagonal
# clears]. Drive it: factory-sim route --layout thesis_real_test.yaml --localization ekf
name: thesis real test 2 x 2 m
notes: "section 6.6: UWB + odometry EKF on a 2 x 2 m route"
bounds_min: [0.0, 0.0]
bounds_max: [2.0, 2.0]
start: [0.4, 0.4]
start_heading_deg: 0.0
obstacles: []
route: [[1.6, 0.4], [1.6, 1.6], [0.4, 1.6], [0.4, 0.9]]
# the anchors at the corners of the area, on its edge [§6.6]
uwb_anchors: [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]
