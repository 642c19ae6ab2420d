# A block of synchronously sampled DAQ channels from one device (load cells, force plate,
# accelerometers, trigger, or simulator truth). Blocks, not samples: 500 Hz per-sample
# messages would saturate rclpy.
#
# header.stamp     data time of the first sample: trial trigger time + first_index / sample_rate_hz
# header.frame_id  device id, e.g. "load_cells"
std_msgs/Header header
# Device id (same as header.frame_id), e.g. load_cells, force_plate, accelerometers, trigger.
string device
# Trial this block belongs to ("" when no trial is running).
string trial_id
# Index of the first sample in this block, counted from the trial trigger (sample 0). [samples]
uint64 first_index
# Sample rate of every channel in the block. [Hz]
float64 sample_rate_hz
# Channel names in column order, e.g. [lc1, lc2, lc3, lc4].
string[] channel_names
# SI unit of each channel, same order, e.g. [N, N, N, N]; "m/s^2", "V", "N.m".
string[] units
# Number of samples (rows) in the block.
uint32 n_samples
# Samples, row-major: data[i * n_channels + j] is sample i of channel j, in the units above.
float64[] data
