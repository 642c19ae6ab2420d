"""DAQ stream framing, version 1 (docs/daq_framing.md): binary frames and CSV lines.

Pure codec: :func:`encode_frame` / :func:`encode_csv` turn a :class:`DaqFrame` into bytes,
:class:`BinaryDecoder` / :class:`CsvDecoder` turn a byte stream (any chunking: TCP reads,
UDP datagrams) back into frames. A decoder never guesses: bytes it cannot decode are
skipped up to the next magic and reported as a :class:`DecodeIssue`, never passed on.
"""
from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field

import numpy as np

from .errors import FramingError

MAGIC = b"HSID"
VERSION = 1
# magic, version, dtype code, flags, channel count, reserved, fs, first index, count, crc32
HEADER = struct.Struct("<4sBBHHHdqII")
HEADER_SIZE = HEADER.size  # 36 bytes
DTYPES = {1: np.dtype("<f4"), 2: np.dtype("<f8")}
DTYPE_CODES = {"float32": 1, "float64": 2}
FLAG_START = 0x1   # first frame of a trial (sample first_index is the trigger or after it)
FLAG_END = 0x2     # last frame of a trial: the DAQ stops after it
MAX_CHANNELS = 1024
MAX_SAMPLES = 1 << 20
CSV_HEADER = "#HSIDAQ"
CSV_END = "#END"


@dataclass
class DaqFrame:
    """A run of consecutive multichannel samples from the DAQ software.

    Attributes:
        first_index: DAQ sample index of row 0 (index 0 = trial trigger), samples.
        fs_hz: sample rate of every channel, Hz.
        samples: (n_samples, n_channels) values in the DAQ's units (scaled by the channel map).
        flags: FLAG_START / FLAG_END bits.
    """

    first_index: int
    fs_hz: float
    samples: np.ndarray
    flags: int = 0

    @property
    def n_samples(self) -> int:
        return int(self.samples.shape[0])

    @property
    def n_channels(self) -> int:
        return int(self.samples.shape[1])

    @property
    def end_of_trial(self) -> bool:
        return bool(self.flags & FLAG_END)

    @property
    def start_of_trial(self) -> bool:
        return bool(self.flags & FLAG_START)


@dataclass(frozen=True)
class DecodeIssue:
    """Something a decoder skipped: ``offset`` bytes/lines into the stream, why."""

    offset: int
    skipped: int
    reason: str


def encode_frame(frame: DaqFrame, dtype: str = "float64") -> bytes:
    """Binary frame: 36-byte little-endian header then sample-major values."""
    if dtype not in DTYPE_CODES:
        raise FramingError(f"encode_frame: dtype must be float32 or float64, got {dtype!r}")
    code = DTYPE_CODES[dtype]
    data = np.asarray(frame.samples, dtype=DTYPES[code])
    if data.ndim != 2 or not 0 < data.shape[1] <= MAX_CHANNELS:
        raise FramingError(f"encode_frame: samples must be (n, 1..{MAX_CHANNELS}), got {data.shape}")
    payload = np.ascontiguousarray(data).tobytes()
    head = HEADER.pack(MAGIC, VERSION, code, int(frame.flags), data.shape[1], 0,
                       float(frame.fs_hz), int(frame.first_index), data.shape[0],
                       zlib.crc32(payload))
    return head + payload


@dataclass
class BinaryDecoder:
    """Reassembles binary frames from arbitrarily chunked bytes (TCP) or datagrams (UDP)."""

    _buf: bytearray = field(default_factory=bytearray)
    _consumed: int = 0  # bytes of the stream already removed from _buf

    def reset(self) -> None:
        """Forget a partial frame (the connection dropped)."""
        self._buf.clear()
        self._consumed = 0

    @property
    def pending_bytes(self) -> int:
        return len(self._buf)

    def feed(self, data: bytes) -> tuple[list[DaqFrame], list[DecodeIssue]]:
        self._buf += data
        frames: list[DaqFrame] = []
        issues: list[DecodeIssue] = []
        while True:
            start = self._buf.find(MAGIC)
            if start < 0:
                # keep a possible partial magic at the end, report the rest as garbage
                keep = len(MAGIC) - 1
                if len(self._buf) > keep:
                    self._skip(len(self._buf) - keep, "no frame magic 'HSID'", issues)
                return frames, issues
            if start > 0:
                self._skip(start, "bytes before frame magic 'HSID'", issues)
            if len(self._buf) < HEADER_SIZE:
                return frames, issues
            head = HEADER.unpack_from(self._buf, 0)
            problem = _header_problem(head)
            if problem:
                self._skip(len(MAGIC), problem, issues)
                continue
            _, _, code, flags, nch, _, fs, first, n, crc = head
            size = HEADER_SIZE + n * nch * DTYPES[code].itemsize
            if len(self._buf) < size:
                return frames, issues
            payload = bytes(self._buf[HEADER_SIZE:size])
            if zlib.crc32(payload) != crc:
                self._skip(len(MAGIC), f"payload CRC mismatch in frame at sample {first} "
                           f"(corrupt or truncated frame)", issues)
                continue
            samples = np.frombuffer(payload, DTYPES[code]).astype(np.float64).reshape(n, nch)
            frames.append(DaqFrame(int(first), float(fs), samples, int(flags)))
            del self._buf[:size]
            self._consumed += size

    def _skip(self, n: int, reason: str, issues: list[DecodeIssue]) -> None:
        issues.append(DecodeIssue(self._consumed, n, reason))
        del self._buf[:n]
        self._consumed += n


def _header_problem(head: tuple) -> str:
    """Why a header cannot be trusted ('' when it can)."""
    _, version, code, _, nch, _, fs, first, n, _ = head
    if version != VERSION:
        return f"unsupported framing version {version} (this driver reads version {VERSION})"
    if code not in DTYPES:
        return f"unknown dtype code {code} (1 = float32, 2 = float64)"
    if not 0 < nch <= MAX_CHANNELS:
        return f"channel count {nch} outside 1..{MAX_CHANNELS}"
    if not (np.isfinite(fs) and fs > 0):
        return f"sample rate {fs} Hz is not a positive number"
    if first < 0:
        return f"first sample index {first} is negative"
    if n > MAX_SAMPLES:
        return f"sample count {n} larger than {MAX_SAMPLES}"
    return ""


# -- CSV lines mode ---------------------------------------------------------------------------
def encode_csv(frame: DaqFrame, with_header: bool = False, precision: int = 17) -> bytes:
    """CSV lines: optional ``#HSIDAQ,1,fs,n_channels`` line, then ``index,v1,…,vN`` per sample,
    then ``#END,next_index`` if the frame ends the trial. ``precision`` significant digits
    (17 round-trips float64 exactly)."""
    lines = []
    if with_header:
        lines.append(f"{CSV_HEADER},{VERSION},{frame.fs_hz!r},{frame.n_channels}")
    fmt = f"%.{precision}g"
    for k, row in enumerate(np.asarray(frame.samples, dtype=float)):
        lines.append(",".join([str(frame.first_index + k)] + [fmt % v for v in row]))
    if frame.end_of_trial:
        lines.append(f"{CSV_END},{frame.first_index + frame.n_samples}")
    return ("\n".join(lines) + "\n").encode()


@dataclass
class CsvDecoder:
    """Reassembles CSV-line samples into frames of consecutive indices (one per feed call)."""

    _partial: bytes = b""
    _fs_hz: float | None = None
    _n_channels: int | None = None
    _line_no: int = 0

    def reset(self) -> None:
        """A new connection must send its ``#HSIDAQ`` line again."""
        self._partial, self._fs_hz, self._n_channels = b"", None, None

    @property
    def pending_bytes(self) -> int:
        return len(self._partial)

    def feed(self, data: bytes) -> tuple[list[DaqFrame], list[DecodeIssue]]:
        text = self._partial + data
        *lines, self._partial = text.split(b"\n")
        frames: list[DaqFrame] = []
        issues: list[DecodeIssue] = []
        run_idx: list[int] = []
        run_rows: list[list[float]] = []

        def close_run(flags: int = 0) -> None:
            if run_rows:
                frames.append(DaqFrame(run_idx[0], self._fs_hz, np.array(run_rows), flags))
            elif flags and frames:
                frames[-1].flags |= flags
            run_idx.clear()
            run_rows.clear()

        for raw in lines:
            self._line_no += 1
            line = raw.decode(errors="replace").strip()
            if not line:
                continue
            if line.startswith(CSV_HEADER):
                close_run()
                problem = self._read_header(line)
                if problem:
                    issues.append(DecodeIssue(self._line_no, 1, problem))
                continue
            if line.startswith(CSV_END):
                close_run(FLAG_END)
                continue
            row, problem = self._parse_row(line)
            if problem:
                issues.append(DecodeIssue(self._line_no, 1, problem))
                continue
            index, values = row
            if run_idx and index != run_idx[-1] + 1:
                close_run()  # a jump in indices starts a new frame; gap handling is downstream
            run_idx.append(index)
            run_rows.append(values)
        close_run()
        return frames, issues

    def _read_header(self, line: str) -> str:
        parts = line.split(",")
        try:
            version, fs, nch = int(parts[1]), float(parts[2]), int(parts[3])
        except (IndexError, ValueError):
            return f"line {self._line_no}: bad header {line!r} (expected #HSIDAQ,1,fs_hz,n_channels)"
        if version != VERSION:
            return f"line {self._line_no}: unsupported CSV framing version {version}"
        if not (fs > 0 and 0 < nch <= MAX_CHANNELS):
            return f"line {self._line_no}: header fs={fs} Hz, channels={nch} out of range"
        self._fs_hz, self._n_channels = fs, nch
        return ""

    def _parse_row(self, line: str) -> tuple[tuple[int, list[float]] | None, str]:
        if self._fs_hz is None:
            return None, f"line {self._line_no}: sample before the #HSIDAQ header line, dropped"
        cells = line.split(",")
        if len(cells) != self._n_channels + 1:
            return None, (f"line {self._line_no}: {len(cells) - 1} values, header says "
                          f"{self._n_channels} channels; line dropped")
        try:
            index = int(cells[0])
        except ValueError:
            return None, f"line {self._line_no}: sample index {cells[0]!r} is not an integer"
        try:
            values = [float(c) for c in cells[1:]]
        except ValueError:
            bad = next(k for k, c in enumerate(cells[1:]) if not _is_float(c))
            return None, (f"line {self._line_no}: column {bad + 1} value {cells[bad + 1]!r} "
                          f"is not a number; line dropped")
        return (index, values), ""


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def make_decoder(mode: str) -> BinaryDecoder | CsvDecoder:
    if mode == "binary":
        return BinaryDecoder()
    if mode == "csv":
        return CsvDecoder()
    raise FramingError(f"framing mode must be 'binary' or 'csv', got {mode!r}")
