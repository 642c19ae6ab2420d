"""Read the header stamp and trial id from the front of a CDR message without decoding it.

Every HSI message starts ``std_msgs/Header header`` then a few strings up to ``trial_id``
(SampleBlock: device, trial_id; most others: trial_id). Reading only that prefix costs
microseconds even for a 10 kB insole block, so the live view can forward raw bytes and
still place each message on its trial's data timeline.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

from rosbags.typesys.store import Typestore

HEADER_TYPE = "std_msgs/msg/Header"
TRIAL_EVENT_TYPE = "hsi_msgs/msg/TrialEvent"
TRIAL_INFO_TYPE = "hsi_msgs/msg/TrialInfo"
TRIAL_EVENT_START = 0
NS_PER_S = 1_000_000_000
# CDR encapsulation header: representation id (0x0000 big, 0x0001 little endian) + options.
# Alignment of the payload is counted from the byte after it.
_ENCAPSULATION_BYTES = 4


@dataclass(frozen=True)
class MessageKey:
    stamp_ns: int | None      # header.stamp; None when the type has no leading header
    trial_id: str             # "" when the type has none or no trial is running
    trial_start: bool         # TrialInfo, or TrialEvent START: a (re)run of trial_id begins


@dataclass(frozen=True)
class PrefixLayout:
    """Which leading fields of a type can be skipped to reach ``trial_id``."""
    has_header: bool
    strings_before_trial_id: int | None   # None: no trial_id reachable through strings
    msgtype: str

    def read(self, cdr: bytes) -> MessageKey:
        """Stamp/trial of one message; a short or malformed buffer raises ValueError."""
        if not self.has_header:
            return MessageKey(None, "", False)
        little = len(cdr) > 1 and cdr[1] & 0x01
        end = "<" if little else ">"
        try:
            sec, nanosec = struct.unpack_from(end + "iI", cdr, _ENCAPSULATION_BYTES)
            pos = _ENCAPSULATION_BYTES + 8
            pos, _frame_id = _read_string(cdr, pos, end)
            trial_id = ""
            if self.strings_before_trial_id is not None:
                for _ in range(self.strings_before_trial_id):
                    pos, _ = _read_string(cdr, pos, end)
                pos, trial_id = _read_string(cdr, pos, end)
        except struct.error as exc:
            raise ValueError(f"truncated CDR message: {exc}") from None
        start = self.msgtype == TRIAL_INFO_TYPE or (
            self.msgtype == TRIAL_EVENT_TYPE and pos < len(cdr) and cdr[pos] == TRIAL_EVENT_START)
        return MessageKey(sec * NS_PER_S + nanosec, trial_id, start)


def _read_string(cdr: bytes, pos: int, end: str) -> tuple[int, str]:
    pos += (-(pos - _ENCAPSULATION_BYTES)) % 4           # uint32 length, 4-byte aligned
    (length,) = struct.unpack_from(end + "I", cdr, pos)
    pos += 4
    if pos + length > len(cdr):
        raise struct.error("string runs past the end of the message")
    text = cdr[pos:pos + max(length - 1, 0)].decode("utf-8", errors="replace")  # drop NUL
    return pos + length, text


def prefix_layout(store: Typestore, msgtype: str) -> PrefixLayout:
    fields = store.fielddefs[msgtype][1]
    has_header = bool(fields) and fields[0][1][1] == HEADER_TYPE
    strings = None
    if has_header:
        for count, (name, (_kind, spec)) in enumerate(fields[1:]):
            if name == "trial_id" and spec == ("string", 0):
                strings = count
                break
            if spec != ("string", 0):
                break
    return PrefixLayout(has_header, strings, msgtype)
