"""DAQ stream core: bytes from the lab's acquisition software → device sample blocks.

Pipeline (pure, no rclpy): framing decoder (``framing``) → sample sequencer (gap, overlap
and restart detection on the sample index) → channel map (columns → devices, SI scaling)
→ blocker (blocks aligned to multiples of ``block_size`` since the trigger, the same
boundaries the simulated lab uses) → trial events from the trigger line (thesis Fig 4.6:
the 10 V pulses mark on/off bridge) and the framing's START/END flags.

Nothing is reordered: samples older than the next expected index are dropped and reported;
missing samples are reported as a gap and the block before the gap is closed early, so a
block never spans missing samples.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..processing.trigger import TriggerTracker
from .channel_map import ChannelMap
from .framing import DaqFrame, make_decoder


@dataclass(frozen=True)
class DeviceBlock:
    """One device's samples [first_index, first_index + n) in SI units."""

    device: str
    channels: tuple[str, ...]
    units: tuple[str, ...]
    first_index: int
    fs_hz: float
    data: np.ndarray
    trial_id: str

    @property
    def n_samples(self) -> int:
        return int(self.data.shape[0])


@dataclass(frozen=True)
class TrialEventOut:
    """kind in messages.EVENT_CODES; ``index`` on the data clock (samples since trigger)."""

    kind: str
    index: int
    trial_id: str
    detail: str = ""


@dataclass(frozen=True)
class TrialStarted:
    trial_id: str
    fs_hz: float


@dataclass(frozen=True)
class StreamIssue:
    """Something the driver reports rather than passes on.

    kind: "gap" (samples never received), "overlap" (samples at or before ones already
    published: duplicates or out of order, dropped), "decode" (bytes that are no valid frame,
    skipped), "mismatch" (frame inconsistent with the channel map, dropped), "connection".
    """

    kind: str
    message: str
    first_index: int = -1
    n_samples: int = 0
    trial_id: str = ""


Item = DeviceBlock | TrialEventOut | TrialStarted | StreamIssue


@dataclass
class StreamStats:
    frames: int = 0
    samples: int = 0
    missing_samples: int = 0
    dropped_samples: int = 0
    gaps: int = 0
    decode_issues: int = 0
    mismatches: int = 0
    trials: int = 0


@dataclass
class _Blocker:
    """Collects consecutive samples of every device, cuts them at block boundaries."""

    block_size: int
    first: int | None = None
    parts: list[dict[str, np.ndarray]] = field(default_factory=list)
    count: int = 0

    def add(self, first: int, devices: dict[str, np.ndarray]) -> list[tuple[int, dict]]:
        if self.first is None:
            self.first = first
        self.parts.append(devices)
        self.count += next(iter(devices.values())).shape[0]
        out = []
        while self.count:
            boundary = (self.first // self.block_size + 1) * self.block_size
            take = boundary - self.first
            if self.count < take:
                break
            out.append(self._take(take))
        return out

    def flush(self) -> list[tuple[int, dict]]:
        return [self._take(self.count)] if self.count else []

    def _take(self, n: int) -> tuple[int, dict]:
        merged = {k: np.concatenate([p[k] for p in self.parts]) if len(self.parts) > 1
                  else self.parts[0][k] for k in self.parts[0]}
        head = {k: v[:n] for k, v in merged.items()}
        rest = {k: v[n:] for k, v in merged.items()}
        first = self.first
        self.count -= n
        self.first = first + n if self.count else None
        self.parts = [rest] if self.count else []
        return first, head


class DaqStreamCore:
    """Turns the DAQ byte stream into an ordered list of blocks, events and issues.

    Args:
        channel_map: stream columns → devices.
        framing: "binary" or "csv" (docs/daq_framing.md).
        block_size: samples per published block (the simulator's default is 25).
        trial_id: name of the first trial; later trials on the same run get ``_2``, ``_3`` ….
    """

    def __init__(self, channel_map: ChannelMap, framing: str = "binary", block_size: int = 25,
                 trial_id: str = "daq_trial") -> None:
        if isinstance(block_size, bool) or int(block_size) != block_size or block_size < 1:
            raise ValueError(f"block_size must be a positive integer, got {block_size!r}")
        self.map = channel_map
        self.decoder = make_decoder(framing)
        self.block_size = int(block_size)
        self.base_trial_id = trial_id
        self.stats = StreamStats()
        self.trial_id = ""
        self._expected: int | None = None   # next sample index of the running trial
        self._blocker = _Blocker(self.block_size)
        self._trigger = TriggerTracker()
        self._specs = {d.device: d for d in channel_map.devices}

    # -- connection life cycle ---------------------------------------------------------------
    def on_disconnect(self, reason: str = "sender closed the connection") -> list[Item]:
        """The sender went away: a partial frame is discarded (reported), blocks so far flushed."""
        items: list[Item] = []
        pending = self.decoder.pending_bytes
        self.decoder.reset()
        note = f"; {pending} bytes of an incomplete frame discarded" if pending else ""
        items.append(StreamIssue("connection", f"{reason}{note}", self._expected or -1, 0,
                                 self.trial_id))
        items += self._flush()
        return items

    # -- data ----------------------------------------------------------------------------------
    def feed(self, data: bytes) -> list[Item]:
        frames, issues = self.decoder.feed(data)
        items: list[Item] = []
        for issue in issues:
            self.stats.decode_issues += 1
            items.append(StreamIssue("decode", f"skipped {issue.skipped} at stream offset "
                                     f"{issue.offset}: {issue.reason}", -1, 0, self.trial_id))
        for frame in frames:
            items += self.on_frame(frame)
        return items

    def on_frame(self, frame: DaqFrame) -> list[Item]:
        problem = self.map.check_stream(frame.n_channels, frame.fs_hz,
                                        f"frame at sample {frame.first_index}")
        if problem:
            self.stats.mismatches += 1
            return [StreamIssue("mismatch", problem + "; frame dropped", frame.first_index,
                                frame.n_samples, self.trial_id)]
        self.stats.frames += 1
        items: list[Item] = []
        if frame.start_of_trial and self._expected is not None:
            items += self._end_trial(self._expected, "new trial started before the END frame")
        if self._expected is None:
            items += self._start_trial(frame)
        first, samples = frame.first_index, frame.samples
        if first < self._expected:
            items += self._overlap(frame)
            drop = self._expected - first
            first, samples = self._expected, samples[drop:]
        elif first > self._expected:
            items += self._gap(first)
        if samples.shape[0]:
            items += self._accept(first, samples)
        if frame.end_of_trial:
            items += self._end_trial(frame.first_index + frame.n_samples, "END frame from the DAQ")
        return items

    # -- internals -------------------------------------------------------------------------------
    def _start_trial(self, frame: DaqFrame) -> list[Item]:
        self.stats.trials += 1
        k = self.stats.trials
        self.trial_id = self.base_trial_id if k == 1 else f"{self.base_trial_id}_{k}"
        self._trigger.reset()
        self._expected = 0
        # START before the trial info: a recorder opens the trial bag on START and then files
        # the info into it (info first would open a stray run bag)
        return [TrialEventOut("start", 0, self.trial_id),
                TrialStarted(self.trial_id, self.map.sample_rate_hz)]

    def _end_trial(self, index: int, detail: str) -> list[Item]:
        items = self._flush()
        items.append(TrialEventOut("end", int(index), self.trial_id, detail))
        self._expected = None
        return items

    def _gap(self, first: int) -> list[Item]:
        missing = first - self._expected
        self.stats.gaps += 1
        self.stats.missing_samples += missing
        where = ("before the driver joined the trial" if self._expected == 0
                 else "(sender restarted or data lost)")
        issue = StreamIssue("gap", f"sample gap: {missing} samples [{self._expected}, {first}) "
                            f"missing {where}", self._expected, missing, self.trial_id)
        items = self._flush()
        items.append(issue)
        self._expected = first
        return items

    def _overlap(self, frame: DaqFrame) -> list[Item]:
        dropped = min(self._expected, frame.first_index + frame.n_samples) - frame.first_index
        self.stats.dropped_samples += dropped
        return [StreamIssue("overlap", f"{dropped} samples [{frame.first_index}, "
                            f"{frame.first_index + dropped}) arrived after sample "
                            f"{self._expected - 1} was published (duplicate or out of order); "
                            f"dropped, not reordered", frame.first_index, dropped, self.trial_id)]

    def _accept(self, first: int, samples: np.ndarray) -> list[Item]:
        n = samples.shape[0]
        self.stats.samples += n
        self._expected = first + n
        devices = self.map.split(samples)
        items: list[Item] = [b for i0, devs in self._blocker.add(first, devices)
                             for b in self._blocks(i0, devs)]
        if "trigger" in devices:
            items += self._trigger_events(devices["trigger"][:, 0], first)
        return items

    def _trigger_events(self, trigger_v: np.ndarray, first: int) -> list[Item]:
        on, off = self._trigger.on_index, self._trigger.off_index
        self._trigger.update(trigger_v, first)
        items: list[Item] = []
        if on is None and self._trigger.on_index is not None:
            items.append(TrialEventOut("on_bridge", self._trigger.on_index, self.trial_id,
                                       "trigger pulse"))
        if off is None and self._trigger.off_index is not None:
            items.append(TrialEventOut("off_bridge", self._trigger.off_index, self.trial_id,
                                       "trigger pulse"))
        return items

    def _flush(self) -> list[Item]:
        return [b for i0, devs in self._blocker.flush() for b in self._blocks(i0, devs)]

    def _blocks(self, first: int, devices: dict[str, np.ndarray]) -> list[DeviceBlock]:
        """One DeviceBlock per device, in channel-map order."""
        return [DeviceBlock(dev, self._specs[dev].names, self._specs[dev].units, first,
                            self.map.sample_rate_hz, data, self.trial_id)
                for dev, data in devices.items()]
