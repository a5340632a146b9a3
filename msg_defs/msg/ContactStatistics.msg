# Contact-quality figures over a sliding window of simulation time (railway practice,
# EN 50317/50367 style). Forces in N, times in s.

# stamp: simulation time at the end of the window.
std_msgs/Header header
# Length of the window actually covered [s].
float64 window_s
# Number of state samples in the window [1].
uint64 samples
# Mean contact force Fm [N].
float64 mean_force_n
# Standard deviation of the contact force sigma [N].
float64 std_force_n
# Actual minimum and maximum of the contact force [N].
float64 min_force_n
float64 max_force_n
# Statistical minimum Fm - 3 sigma and maximum Fm + 3 sigma [N].
float64 statistical_min_force_n
float64 statistical_max_force_n
# The same figures on the force low-passed at the monitor's filter cut-off (default 20 Hz) [N].
float64 filter_cutoff_hz
float64 mean_force_filtered_n
float64 std_force_filtered_n
float64 statistical_min_force_filtered_n
float64 statistical_max_force_filtered_n
# Time without contact / window time, all losses counted [percent].
float64 loss_of_contact_percent
# Time without contact / window time, only losses >= arc_min_duration_s counted (NQ) [percent].
float64 arcing_percent
# Minimum duration for a loss to count as an arc [s].
float64 arc_min_duration_s
# Losses of contact that ended in the window, all and >= arc_min_duration_s [1].
uint32 losses
uint32 arcs
# Impacts per second of simulation time in the window [1/s].
float64 impact_rate_hz
# Largest impact approach velocity in the window [m/s].
float64 max_approach_velocity_mps
# State messages missing in the window, from gaps in the sequence numbers [1].
uint64 missing_samples
