# One footstep detected from an insole's total force (thesis 5.5.1). Indices on the data clock.
std_msgs/Header header
string trial_id
# "left" or "right".
string foot
# Surface the step was on: "BS" (bridge), "RS" (rigid floor) or "" unknown.
string surface
# Heel strike and toe off. [samples since trigger]
uint64 heel_strike_index
uint64 toe_off_index
# First (heel) peak, mid-stance trough, second (toe-off) peak. [samples since trigger]
uint64 peak1_index
uint64 trough_index
uint64 peak2_index
# Forces at those points. [N]
float64 peak1_n
float64 trough_n
float64 peak2_n
# Step frequency from this heel strike to the previous one of the other foot; NaN for the first. [Hz]
float64 step_frequency_hz
# Pacing frequency averaged over the last step pair. [Hz]
float64 pacing_hz
# Force-plate check (SPEC 4): the step was on the plate and passed the full-contact test.
bool on_force_plate
bool full_contact
