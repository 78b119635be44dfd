# The Pozyx ultra-wideband positioning of the thesis robot (§4.1.2, pp. 62-64) and the Kalman
# filter that fuses it with the odometry (§4.1.2 "Robot Software", §4.1.3).
# Sources: [§n] a thesis section; [Pozyx] the maker's published figures the issue quotes;
# [chosen] neither gives a number, so one is picked and the reason stated.
# Schema: factory_sim/config/uwb.py (UwbConfig). The anchors are the floor's: a scenario's
# `uwb_anchors:` (default: its four corners inset 0.2 m, as §6.6's four anchors framed the area).
name: Pozyx UWB
# "UWB with an average error of 10-20 cm" [§4.1.2]; "a precision of 10 cm" [§4.1.2, Pozyx].
# Taken as one standard deviation of Gaussian range noise, the low end [chosen].
sigma_m: 0.10
# "60 Hz of operating frequency divided by the number of fixed anchors" [§4.1.2]: 60 ranges a
# second in all, one anchor at a time, round-robin.
rate_hz: 60.0
# Lost ranges: none in the thesis' small test area [chosen]; raise it to study a radio shadow.
dropout: 0.0
# A blocked line of sight arrives late, so the range is long: Pozyx quotes 92 mm mean error in
# line of sight and 140 mm blocked [Pozyx]; behind a machine the first path is attenuated and a
# reflection is measured, tens of centimetres longer [chosen: 0.30 m, noise 0.20 m].
nlos_bias_m: 0.30
nlos_sigma_m: 0.20
# The Kalman filter on the robot's Raspberry Pi [§4.1.2]; its equations are not in the thesis
# ("not on the scope of this work"), so this is an EKF of the usual form [chosen].
ekf:
  # Each wheel's travel believed to within the robot's slip, 2 mm per square root of metre
  # (thesis_amr.yaml's odometry_errors), and a 0.3 % diameter error (its 0.2 % with margin).
  wheel_noise_m_per_sqrt_m: 0.002
  wheel_scale_std: 0.003
  # A range whose squared innovation exceeds 9 variances (3 sigma; chi-square with one degree
  # of freedom, 99.7 %) is refused as an outlier, as a late NLOS range mostly is [chosen].
  gate_chi2: 9.0
  # An anchor behind a machine is late by about the gate's width on every range, so the gate
  # alone lets half of them through: each anchor's innovations (in standard deviations) are
  # averaged, the newest weighing 0.2 (about the last five ranges, a third of a second at
  # 15 Hz an anchor), and while the mean exceeds 1.5 the anchor's ranges are refused. A line of
  # sight averages 0 +- 0.33, so it is almost never refused; a 0.3 m bias averages ~3 [chosen].
  nlos_innovation_limit: 1.5
  nlos_innovation_weight: 0.2
  # The robot starts where it is told it is (the route's start) [chosen].
  initial_sigma_m: 0.05
  initial_sigma_deg: 5.0
