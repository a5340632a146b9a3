# Parameters of the speed_command node: a step sequence 10 -> 30 -> 40 km/h.
speed_command:
  ros__parameters:
    initial_speed_kmh: 10.0
    times_s: [5.0, 10.0]
    speeds_kmh: [30.0, 40.0]
    modes: [ramp, hold]
