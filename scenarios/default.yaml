# The default scenario of panto_ros (bringup --scenario scenarios/default.yaml):
# ramp from standstill through the analytic critical speed (25.5 km/h for the Table 1
# defaults) up to 40 km/h over 20 s, then hold 40 km/h to 30 s; as fast as possible.
name: default
description: ramp 0 -> 40 km/h over 20 s through the critical speed, hold to 30 s
simulator:
  duration_s: 30.0
  real_time_factor: 0.0
  publish_rate_hz: 1000.0
speed:
  initial_speed_kmh: 0.0
  schedule:
    - {t: 20.0, speed_kmh: 40.0, mode: ramp}
    - {t: 30.0, speed_kmh: 40.0, mode: hold}
contact_monitor:
  window_s: 1.0
  stats_rate_hz: 10.0
# record: {output: bags/default}     # uncomment to record the run (recorder parameters)
