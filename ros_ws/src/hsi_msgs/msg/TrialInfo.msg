# Metadata of one walking trial. Published latched (TRANSIENT_LOCAL) at trial start and
# stored in the trial's bag.
std_msgs/Header header
# Unique trial name; the bag is named after it.
string trial_id
# Subject identifier (pseudonymous).
string subject_id
# Subject mass. [kg]
float64 subject_mass_kg
# Target pacing frequency (metronome). [Hz]
float64 target_pacing_hz
# Surface sequence walked in this trial, e.g. ["BS", "RS"] (bridge surface, rigid surface).
string[] surfaces
# Bridge preset name, e.g. "monash", "warwick", or "custom".
string bridge_preset
# DAQ sample rate shared by all devices. [Hz]
float64 sample_rate_hz
# Insole calibration factors (raw count sum per newton) for left/right; 0 = not calibrated yet.
float64 insole_left_raw_per_n
float64 insole_right_raw_per_n
# Where the data come from: "sim", "daq", "import", "replay".
string source
# Simulator seed (sim only; 0 otherwise).
uint64 seed
# Free-form notes (operator, conditions).
string notes
