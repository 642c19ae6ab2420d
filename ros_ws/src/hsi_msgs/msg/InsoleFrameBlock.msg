# A block of in-shoe pressure insole frames (Tekscan F-Scan style) for one foot.
# Raw 8-bit sensel values; calibration to newtons happens in processing.
std_msgs/Header header
# Foot: "left" or "right".
string foot
string trial_id
# Index of the first frame, counted from the trial trigger, on the DAQ sample clock. [samples]
uint64 first_index
# Frame rate (same clock as the DAQ blocks). [Hz]
float64 frame_rate_hz
# Sensel grid size.
uint16 rows
uint16 cols
# Number of frames in this block.
uint32 n_frames
# Area of one sensel. [m^2]
float64 sensel_area_m2
# Raw value at which a sensel saturates (255 for 8-bit).
uint8 saturation_raw
# Raw sensel values, frame-major then row-major: data[(f * rows + r) * cols + c]. [raw counts]
uint8[] data
