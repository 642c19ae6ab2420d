"""Trial metadata as stored in a bag's ``custom_data`` (strings, keys prefixed ``hsi.``)."""
from __future__ import annotations

TRIAL_INFO_TYPE = "hsi_msgs/msg/TrialInfo"
TRIAL_EVENT_TYPE = "hsi_msgs/msg/TrialEvent"

INFO_FIELDS = ("trial_id", "subject_id", "subject_mass_kg", "target_pacing_hz", "surfaces",
               "bridge_preset", "sample_rate_hz", "insole_left_raw_per_n",
               "insole_right_raw_per_n", "source", "seed", "notes")


def custom_data_from_info(info) -> dict[str, str]:
    """Flatten a decoded TrialInfo (rosbags or rclpy object) into custom_data strings."""
    data = {}
    for name in INFO_FIELDS:
        value = getattr(info, name, None)
        if value is None:
            continue
        if isinstance(value, (list, tuple)):
            value = ",".join(str(v) for v in value)
        data[f"hsi.{name}"] = str(value)
    return data
