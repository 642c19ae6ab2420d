"""Pure decisions of the live view: topic selection, throttling, log time.

Everything takes times as arguments (nanoseconds) so it is tested without clocks or ROS.
"""
from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field

NS_PER_S = 1_000_000_000
# CDR encapsulation header: 2-byte representation id (0x0000 big end., 0x0001 little end.)
# + 2 option bytes. A message whose first field is std_msgs/Header starts its payload with
# builtin_interfaces/Time {int32 sec, uint32 nanosec}, 4-byte aligned right after it.
_CDR_HEADER_BYTES = 4


def header_stamp_ns(cdr: bytes) -> int | None:
    """header.stamp of a CDR message whose first field is a std_msgs/Header; None if short."""
    if len(cdr) < _CDR_HEADER_BYTES + 8:
        return None
    little = cdr[1] & 0x01
    sec, nanosec = struct.unpack_from("<iI" if little else ">iI", cdr, _CDR_HEADER_BYTES)
    return sec * NS_PER_S + nanosec


@dataclass
class TopicSelector:
    """Topics to forward: explicit names plus a regex; excluded ones never."""
    regex: str
    topics: tuple[str, ...] = ()
    exclude_regex: str = ""

    def __post_init__(self) -> None:
        self._include = re.compile(self.regex) if self.regex else None
        self._exclude = re.compile(self.exclude_regex) if self.exclude_regex else None

    def wants(self, topic: str) -> bool:
        if self._exclude is not None and self._exclude.search(topic):
            return False
        return topic in self.topics or bool(self._include and self._include.search(topic))


@dataclass
class RateLimiter:
    """At most ``max_rate_hz`` messages per second on topics matching ``regex``.

    Insole frame blocks are ~10 kB each at 50 blocks/s per foot (more when the simulator runs
    faster than real time); a viewer only needs a few per second to show the pressure.
    """
    regex: str
    max_rate_hz: float
    _pattern: re.Pattern | None = field(init=False, default=None)
    _last_ns: dict[str, int] = field(init=False, default_factory=dict)

    def __post_init__(self) -> None:
        self._pattern = re.compile(self.regex) if self.regex and self.max_rate_hz > 0 else None

    def throttles(self, topic: str) -> bool:
        return bool(self._pattern and self._pattern.search(topic))

    def allow(self, topic: str, now_ns: int) -> bool:
        if not self.throttles(topic):
            return True
        last = self._last_ns.get(topic)
        if last is not None and now_ns - last < NS_PER_S / self.max_rate_hz:
            return False
        self._last_ns[topic] = now_ns
        return True


@dataclass
class DataClock:
    """Log time of forwarded messages on one data timeline.

    Header stamps are data time since the trial trigger (CONTRACTS.md), not wall time, so
    they restart at 0 every trial. Forwarding them as-is would put every trial in 1970 on top
    of each other; forwarding the receive time instead would shift model predictions (which
    lag the measurement by the model's latency) against the measured data they predict.
    So a trial's data time is anchored to the wall time its first stamped message arrived:
    log time = anchor + stamp, and measured/predicted samples keep their alignment. A stamp
    jumping back by more than ``reanchor_backwards_s`` is a new trial (or a restarted
    source) and re-anchors so the timeline keeps going forward. Messages without a stamp
    (zero, or no header) are placed at the latest data time seen.
    ``mode="receive"`` uses the receive time for everything.
    """
    mode: str = "data"
    reanchor_backwards_s: float = 5.0
    anchor_ns: int | None = None
    latest_ns: int = 0          # latest log time handed out

    def __post_init__(self) -> None:
        if self.mode not in ("data", "receive"):
            raise ValueError(f"log_time must be 'data' or 'receive', not {self.mode!r}")

    def log_time_ns(self, stamp_ns: int | None, receive_ns: int) -> int:
        if self.mode == "receive":
            return receive_ns
        if not stamp_ns or stamp_ns < 0:
            return self.latest_ns if self.anchor_ns is not None else receive_ns
        if self.anchor_ns is None or self._is_new_timeline(stamp_ns):
            # max(): a new trial never starts before anything already shown.
            self.anchor_ns = max(receive_ns, self.latest_ns + 1) - stamp_ns
        log_ns = self.anchor_ns + stamp_ns
        self.latest_ns = max(self.latest_ns, log_ns)
        return log_ns

    def _is_new_timeline(self, stamp_ns: int) -> bool:
        return self.anchor_ns + stamp_ns < self.latest_ns - self.reanchor_backwards_s * NS_PER_S
