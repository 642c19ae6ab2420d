# A trial event on the data clock (thesis Fig 4.6: trigger marks start and the on/off-bridge window).
uint8 START=0
uint8 ON_BRIDGE=1
uint8 OFF_BRIDGE=2
uint8 END=3
uint8 RS_START=4
uint8 RS_END=5
std_msgs/Header header
string trial_id
# One of the constants above.
uint8 event
# Sample index of the event since the trial trigger. [samples]
uint64 sample_index
# Human-readable detail (e.g. why a trial ended).
string detail
