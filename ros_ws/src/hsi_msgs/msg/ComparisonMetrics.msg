# Live measured-vs-predicted comparison for one model, running since the trial start.
std_msgs/Header header
string trial_id
string model
# Last sample index included. [samples since trigger]
uint64 sample_index
# Running envelope (peak |a| over the last second) of measured and predicted. [m/s^2]
float64 measured_envelope_m_s2
float64 predicted_envelope_m_s2
# Running max |a| so far. [m/s^2]
float64 measured_max_abs_m_s2
float64 predicted_max_abs_m_s2
# Running max of the 1-s RMS so far. [m/s^2]
float64 measured_max_rms_1s_m_s2
float64 predicted_max_rms_1s_m_s2
# Relative error of the model so far: (predicted - measured) / measured of max 1-s RMS. [-]
float64 relative_error
# Setra comfort class (1..4 = CL1..CL4) of measured and predicted max |a|.
uint8 measured_comfort_class
uint8 predicted_comfort_class
# Tracked coupled-system bridge-mode frequency and damping ratio (NaN if not tracked). [Hz], [-]
float64 system_frequency_hz
float64 system_damping_ratio
