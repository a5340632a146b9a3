# One loss of contact between strip and line: from separation to the restoring impact.

# stamp: simulation time at which the event ended (contact restored).
std_msgs/Header header
# Index of this event from 0 per monitor run.
uint64 event_index
# Simulation time of separation.
builtin_interfaces/Time start
# Simulation time at which contact was restored.
builtin_interfaces/Time end
# end - start [s].
float64 duration_s
# Largest gap observed during the event [m].
float64 max_gap_m
# Number of impacts during the event (the restoring impact and any bounces) [1].
uint32 impacts
# Largest approach velocity of those impacts [m/s].
float64 max_approach_velocity_mps
# Running speed at the end of the event [m/s].
float64 speed_mps
# True when duration_s >= the monitor's arc threshold (railway practice: 5 ms).
bool is_arc
