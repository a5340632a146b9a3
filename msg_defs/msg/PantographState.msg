# State of the pantograph model at one instant of simulation time.
# Coordinates follow the model of the paper (Eq. 1-2): vertical displacements in metres,
# positive AWAY from the contact line, measured from the unloaded-spring reference.
# Static equilibrium (defaults): body 4 mm, strip and line 12 mm, contact force 120 N.

# stamp: simulation time of this sample; frame_id: "panto".
std_msgs/Header header
# Consecutive sample number from 0 per simulator run (restarts at 0 after a reset);
# a gap in it means a lost message.
uint64 sequence
# Running speed V of the vehicle [m/s].
float64 speed_mps
# Contact strip displacement x_e [m].
float64 strip_displacement_m
# Contact strip velocity dx_e/dt [m/s].
float64 strip_velocity_mps
# Vehicle body displacement x_b [m].
float64 body_displacement_m
# Vehicle body velocity dx_b/dt [m/s].
float64 body_velocity_mps
# Contact line (corrugated surface) displacement x_t [m].
float64 line_displacement_m
# Contact line velocity dx_t/dt at the strip [m/s].
float64 line_velocity_mps
# Gap g = x_e - x_t [m]; 0 in contact, > 0 in free flight.
float64 gap_m
# Contact force P exerted by the line on the strip [N]; >= 0 in contact, 0 in free flight.
float64 contact_force_n
# True while the strip touches the line (contact mode).
bool in_contact
# Number of impacts since the start of the run.
uint64 impact_count
# Phase of the corrugation under the strip, theta = 2 pi s / lambda modulo 2 pi [rad].
float64 corrugation_phase_rad
# Mechanical energy of strip and body (kinetic + spring potential) [J].
float64 mechanical_energy_j
