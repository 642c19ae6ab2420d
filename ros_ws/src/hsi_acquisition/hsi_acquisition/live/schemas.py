"""Foxglove channel descriptions of ROS topics: ``ros2msg`` schema text + ``cdr`` payloads.

The schema is the message definition with its dependencies concatenated in the rosbag2/MCAP
``ros2msg`` layout (``====`` separator lines, ``MSG: pkg/Name`` headers), which the Foxglove
app parses to decode the raw CDR bytes we forward untouched.
"""
from __future__ import annotations

from dataclasses import dataclass

from rosbags.typesys.store import Typestore

HEADER_TYPE = "std_msgs/msg/Header"


class SchemaError(Exception):
    """A topic's type has no definition here (not built / not on AMENT_PREFIX_PATH)."""


@dataclass(frozen=True)
class ChannelSpec:
    topic: str
    msgtype: str            # "pkg/msg/Name"
    schema_text: str        # concatenated ros2msg definition
    has_header: bool        # first field is std_msgs/Header (stamp at a fixed CDR offset)

    @property
    def schema_name(self) -> str:
        return self.msgtype


def channel_spec(store: Typestore, topic: str, msgtype: str) -> ChannelSpec:
    if msgtype not in store.fielddefs:
        raise SchemaError(f"{topic}: type {msgtype} unknown to the typestore; build the "
                          f"workspace and source scripts/env.sh")
    text, _md5 = store.generate_msgdef(msgtype)
    fields = store.fielddefs[msgtype][1]
    first_type = fields[0][1][1] if fields else None
    return ChannelSpec(topic, msgtype, text, first_type == HEADER_TYPE)
