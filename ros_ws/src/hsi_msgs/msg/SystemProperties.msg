# Tracked frequency and damping of the coupled bridge-pedestrian system's bridge mode
# (eigenvalues of the coupled state matrix, f = |lambda|/2pi, xi = -Re(lambda)/|lambda|, thesis 2.5.2).
std_msgs/Header header
string trial_id
# Model whose system is tracked, e.g. "MSMD_calibrated".
string model
uint64 sample_index
float64 frequency_hz
float64 damping_ratio
