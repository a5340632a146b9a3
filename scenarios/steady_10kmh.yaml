# Continuous contact is restored at 10 km/h (paper Figure 2): impacts die out within ~2 ms.
name: steady_10kmh
description: constant 10 km/h for 5 s, real time
simulator:
  initial_speed_kmh: 10.0
  duration_s: 5.0
  real_time_factor: 1.0
speed:
  speed_kmh: 10.0
