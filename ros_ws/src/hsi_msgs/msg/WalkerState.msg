# Processed walker state for a block of samples: position from the support load cells by
# static equilibrium (thesis eq 6.13/6.14) and the velocity from a line fit.
std_msgs/Header header
string trial_id
uint64 first_index
float64 sample_rate_hz
# Along-span walker position from support A, per sample; NaN when blanked. [m]
float64[] x_m
# Lateral walker position from the centreline (+ = right), per sample; NaN when blanked. [m]
float64[] y_m
# True where the walker is on the bridge (trigger window), per sample.
bool[] on_bridge
# True where x_m/y_m are valid (enough walker force to divide by, sensors healthy), per sample.
bool[] valid
# Walking velocity so far, from the straight-line fit of x_m(t) on the bridge; NaN if unknown. [m/s]
float64 velocity_m_s
# Current pacing frequency estimate from the insole footsteps; NaN if unknown. [Hz]
float64 pacing_hz
