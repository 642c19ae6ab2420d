# Dynamic load factors of a walking force (SPEC 6, thesis 5.5).
std_msgs/Header header
string trial_id
# Surface: "BS" or "RS".
string surface
# Instrument: "insoles", "load_cells", "force_plate".
string instrument
# Pacing frequency and walker weight used. [Hz], [N]
float64 pacing_hz
float64 weight_n
# Harmonic frequencies k*f_w. [Hz]
float64[] harmonic_frequency_hz
# DLF_k = amplitude at k*f_w / W_p. [-]
float64[] dlf
# Phase of each harmonic. [rad]
float64[] phase_rad
