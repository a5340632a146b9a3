# Parameters of the simulator node (ros2 run panto_ros simulator --ros-args
# --params-file config/simulator.yaml). SI units unless the name says otherwise.
simulator:
  ros__parameters:
    strip_mass_kg: 10.0
    body_mass_kg: 3000.0
    pantograph_stiffness_n_per_m: 15000.0
    suspension_stiffness_n_per_m: 30000.0
    corrugation_amplitude_m: 0.00025
    corrugation_wavelength_m: 0.2
    suspension_preload_m: 0.004
    initial_speed_kmh: 0.0
    publish_rate_hz: 1000.0
    clock_rate_hz: 100.0
    real_time_factor: 1.0
    duration_s: 0.0
    frame_id: panto
