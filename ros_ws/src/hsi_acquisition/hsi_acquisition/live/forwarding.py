"""Pure decisions of the live view: topic selection, throttling, log time.

Everything takes times as arguments (nanoseconds) so it is tested without clocks or ROS.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

NS_PER_S = 1_000_000_000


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
    of each other; forwarding the receive time instead would shift processed data and model
    predictions (which lag the raw data by their processing time) against the measurement
    they belong to. So each trial gets an anchor, the wall time its first message arrived,
    and log time = anchor + stamp: every topic of a trial keeps its sample alignment however
    late it arrives. A trial start (TrialInfo or the START event) re-anchors its trial, so a
    re-run under the same trial id goes after what was shown before, never on top of it.
    Messages without a trial (diagnostics, or trial_id "") go at the latest log time.
    ``mode="receive"`` uses the receive time for everything.
    """
    mode: str = "data"
    anchors_ns: dict[str, int] = field(default_factory=dict)   # trial id -> anchor
    latest_ns: int = 0                                         # latest log time handed out

    def __post_init__(self) -> None:
        if self.mode not in ("data", "receive"):
            raise ValueError(f"log_time must be 'data' or 'receive', not {self.mode!r}")

    def log_time_ns(self, trial_id: str, stamp_ns: int | None, receive_ns: int,
                    trial_start: bool = False) -> int:
        if self.mode == "receive":
            return receive_ns
        if not trial_id or stamp_ns is None or stamp_ns < 0:
            if not self.anchors_ns:  # no trial yet: the timeline is the wall clock
                self.latest_ns = max(self.latest_ns, receive_ns)
            return self.latest_ns
        if trial_start or trial_id not in self.anchors_ns:
            # max(): a new trial never starts before anything already handed out.
            self.anchors_ns[trial_id] = max(receive_ns, self.latest_ns + 1) - stamp_ns
        log_ns = self.anchors_ns[trial_id] + stamp_ns
        self.latest_ns = max(self.latest_ns, log_ns)
        return log_ns
