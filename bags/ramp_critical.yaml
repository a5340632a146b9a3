# Golden bag: from 20 km/h, ramp at 1 km/h per s to 32 km/h (t = 12 s), hold to 15 s:
# the ramp crosses the analytic critical speed (25.495 km/h for Table 1) at t = 5.5 s,
# after which impacts persist.
name: ramp_critical
description: ramp 20 -> 32 km/h over 12 s across the critical speed, hold to 15 s
simulator: {initial_speed_kmh: 20.0, duration_s: 15.0, real_time_factor: 0.0}
speed:
  initial_speed_kmh: 20.0
  schedule:
    - {t: 12.0, speed_kmh: 32.0, mode: ramp}
    - {t: 15.0, speed_kmh: 32.0, mode: hold}
contact_monitor: {window_s: 1.0, stats_rate_hz: 10.0}
