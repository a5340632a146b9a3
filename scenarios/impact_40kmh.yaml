# Persistent impact oscillation at 40 km/h (paper Figure 2): one impact per corrugation
# period (18 ms), beat-like modulation on the long time scale; recorded to a bag.
name: impact_40kmh
description: constant 40 km/h for 10 s, as fast as possible, recorded
simulator:
  initial_speed_kmh: 40.0
  duration_s: 10.0
  real_time_factor: 0.0
speed:
  speed_kmh: 40.0
record:
  output: bags/impact_40kmh
