# Processed ground reaction forces and mid-span acceleration for a block of samples.
std_msgs/Header header
string trial_id
uint64 first_index
float64 sample_rate_hz
# Walker's vertical force on the bridge from the load cells, bridge inertial force M_I*a_mid
# removed and static deck weight tared (G_BS = G_lc - G_I). [N]
float64[] bridge_force_n
# Force-plate vertical force corrected by its moving mass (G_fp_raw - M_fp*a_b). [N]
float64[] force_plate_fz_n
# Calibrated insole total force, swing-phase zeroed, per foot. [N]
float64[] insole_left_n
float64[] insole_right_n
# Mean of the two mid-span accelerometers, unfiltered. [m/s^2]
float64[] acceleration_mid_m_s2
# Same, causally filtered live (Butterworth, SPEC 4). [m/s^2]
float64[] acceleration_filtered_m_s2
# Group delay of the causal filter at the bridge frequency. [s]
float64 filter_delay_s
# Inertial mass used for G_I. [kg]
float64 inertial_mass_kg
# Validity per sample of bridge_force_n / insole forces (false = a sensor is suspect).
bool[] bridge_force_valid
bool[] insole_valid
