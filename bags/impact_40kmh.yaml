# Golden bag: constant 40 km/h for 5 s (paper Figure 2b/c): persistent impact
# oscillation, one impact per corrugation period (18 ms).
name: impact_40kmh
description: 40 km/h for 5 s, as fast as possible
simulator: {initial_speed_kmh: 40.0, duration_s: 5.0, real_time_factor: 0.0}
speed: {speed_kmh: 40.0}
contact_monitor: {window_s: 1.0, stats_rate_hz: 10.0}
