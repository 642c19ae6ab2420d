"""Live view core (no rclpy): which topics to forward to Foxglove, their ``ros2msg`` schemas,
throttling of bulky topics and the log time of each forwarded message."""
from .forwarding import DataClock, RateLimiter, TopicSelector, header_stamp_ns
from .schemas import ChannelSpec, SchemaError, channel_spec

__all__ = ["ChannelSpec", "DataClock", "RateLimiter", "SchemaError", "TopicSelector",
           "channel_spec", "header_stamp_ns"]
