# A running-speed command for the simulator. SI units: speeds in m/s.

# stamp: time the command was issued (simulation time of the issuer).
std_msgs/Header header
# Target running speed V [m/s], >= 0 and finite.
float64 target_speed_mps
# Simulation time from which the command applies. A time already passed applies at once
# (and is logged as late); zero means "now".
builtin_interfaces/Time apply_at
# Ramp rate [m/s^2]: 0 means a step to the target at apply_at; > 0 means a linear ramp
# from the current speed to the target at this rate, starting at apply_at.
float64 ramp_rate_mps2
