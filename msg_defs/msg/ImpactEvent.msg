# One impact of the contact strip on the contact line, at its exact simulation time.
# Velocities are along the model axis, positive AWAY from the line (see PantographState).

# Cause of the impact.
uint8 CAUSE_GAP_CLOSURE=0      # the gap closed in free flight
uint8 CAUSE_SPEED_CHANGE=1     # a speed step in contact made the line move into the strip
uint8 CAUSE_INITIAL_STATE=2    # the initial state had the line moving into the strip

# stamp: simulation time of the impact.
std_msgs/Header header
# Index of this impact from 0 per simulator run.
uint64 impact_index
# Relative approach velocity of strip towards line just before impact, x_t' - x_e' [m/s], >= 0.
float64 approach_velocity_mps
# Strip velocity just before the impact [m/s].
float64 strip_velocity_before_mps
# Strip velocity just after the impact, from the impact law (paper Eq. 10) [m/s];
# the line velocity when chatter_end (the strip then sticks to the line).
float64 strip_velocity_after_mps
# Contact line velocity at the impact [m/s].
float64 line_velocity_mps
# Impulse the line gives the strip, m_e (v_after - v_before) [N s], >= 0.
float64 impulse_ns
# Mechanical energy dissipated, m_e (1 - alpha^2) u^2 / 2 with u the approach velocity,
# or m_e u^2 / 2 when chatter_end (the whole accumulated sequence) [J], >= 0.
float64 energy_loss_j
# Coefficient of restitution alpha used [1].
float64 restitution
# Running speed at the impact [m/s].
float64 speed_mps
# True when this impact starts the unresolved tail of a chatter (Zeno) sequence: the
# rebounds that follow are summed up to their accumulation point and contact is restored.
bool chatter_end
# One of the CAUSE_* constants.
uint8 cause
