"""Live view core (no rclpy): which topics to forward to Foxglove, their ``ros2msg`` schemas,
throttling of bulky topics and the log time of each forwarded message."""
from .cdr_prefix import MessageKey, PrefixLayout, prefix_layout
from .forwarding import DataClock, RateLimiter, TopicSelector
from .schemas import ChannelSpec, SchemaError, channel_spec

__all__ = ["ChannelSpec", "DataClock", "RateLimiter", "SchemaError", "TopicSelector",
           "MessageKey", "PrefixLayout", "channel_spec", "prefix_layout"]
