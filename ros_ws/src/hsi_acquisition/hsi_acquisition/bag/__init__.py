"""Trial bags: MCAP rosbag2 recording, reading, info, repair and replay schedules.

Pure Python (rosbags, mcap); the ROS side lives in ``hsi_acquisition.ros``.
"""
