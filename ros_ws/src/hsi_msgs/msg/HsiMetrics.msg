# HSI metrics of one trial (experimental-numerical programme, thesis Fig 4.2 / 6.1).
std_msgs/Header header
string trial_id
# Response metric the R values use, e.g. "max_rms_1s" or "a_max".
string response_metric
# Measured response and MF simulations from the rigid-surface and bridge-surface forces. [m/s^2]
float64 r_m
float64 r_rs
float64 r_bs
# Code-model responses, names and values. [m/s^2]
string[] code_models
float64[] r_cm
# Other model predictions (e.g. MSMD, EMF), names and values. [m/s^2]
string[] models
float64[] r_model
# Delta_S2HI = (R_RS - R_BS)/R_M, Delta_H2SI = (R_BS - R_M)/R_M, Delta_HSI = sum. [-]
float64 delta_s2hi
float64 delta_h2si
float64 delta_hsi
# R_M / R_RS. [-]
float64 rm_over_rrs
# Setra comfort class of the measured response (1..4).
uint8 comfort_class
