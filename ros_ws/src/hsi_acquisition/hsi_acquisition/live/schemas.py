"""Foxglove channel descriptions of ROS topics: ``ros2msg`` schema text + ``cdr`` payloads.

The schema is the message definition with its dependencies concatenated in the rosbag2/MCAP
``ros2msg`` layout (``====`` separator lines, ``MSG: pkg/Name`` headers), which the Foxglove
app parses to decode the raw CDR bytes we forward untouched.
"""
from __future__ import annotations

from dataclasses import dataclass

from rosbags.typesys.store import Typestore

from .cdr_prefix import PrefixLayout, prefix_layout


class SchemaError(Exception):
    """A topic's type has no definition here (not built / not on AMENT_PREFIX_PATH)."""


@dataclass(frozen=True)
class ChannelSpec:
    topic: str
    msgtype: str            # "pkg/msg/Name"
    schema_text: str        # concatenated ros2msg definition
    prefix: PrefixLayout    # where header stamp and trial id sit in the CDR bytes

    @property
    def schema_name(self) -> str:
        return self.msgtype


def channel_spec(store: Typestore, topic: str, msgtype: str) -> ChannelSpec:
    if msgtype not in store.fielddefs:
        raise SchemaError(f"{topic}: type {msgtype} unknown to the typestore; build the "
                          f"workspace and source scripts/env.sh")
    # ros_version=2: ROS 2 spelling (builtin_interfaces/Time with its own MSG: section);
    # the default ROS 1 form writes `time stamp`, which ROS 2 schema parsers reject.
    text, _md5 = store.generate_msgdef(msgtype, ros_version=2)
    return ChannelSpec(topic, msgtype, text, prefix_layout(store, msgtype))
