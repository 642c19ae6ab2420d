# A block of predicted bridge response from one model, aligned to the measured sample indices.
std_msgs/Header header
string trial_id
# Model name, e.g. "MF_measured", "MF_code", "MSMD_calibrated", "EMF".
string model
# Force driving the model, e.g. "measured_bs", "code:young", "measured_rs".
string force_source
uint64 first_index
float64 sample_rate_hz
# Along-span location of the predicted response (the accelerometers). [m]
float64 output_x_m
# Predicted vertical acceleration at output_x_m, one per sample. [m/s^2]
float64[] acceleration_m_s2
# Predicted vertical displacement at output_x_m, one per sample. [m]
float64[] displacement_m
