# Golden bag: constant 10 km/h for 5 s from the static state (paper Figure 2a): the
# initial impacts die out within ~1 ms and continuous contact holds (mean force 120 N).
name: steady_10kmh
description: 10 km/h for 5 s, as fast as possible
simulator: {initial_speed_kmh: 10.0, duration_s: 5.0, real_time_factor: 0.0}
speed: {speed_kmh: 10.0}
contact_monitor: {window_s: 1.0, stats_rate_hz: 10.0}
