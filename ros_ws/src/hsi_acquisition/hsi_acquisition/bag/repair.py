"""``hsi repair``: recover a bag whose recorder died before closing it.

An unclosed MCAP has no summary or footer and rosbag2 writes ``metadata.yaml`` only on
close, so default-mode readers find nothing (SPEC §8). This stream-reads the file record by
record with ``mcap``'s non-seeking reader, keeps every complete message up to the first
damaged record, and writes a new, properly closed bag (metadata regenerated, trial metadata
taken from the recorded trial-info topic). The input is never modified.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from .errors import BagError
from .trial_metadata import TRIAL_INFO_TYPE, custom_data_from_info
from .writer import TrialBagWriter

MCAP_MAGIC = b"\x89MCAP0\r\n"


@dataclass
class RepairResult:
    source: Path
    output: Path
    messages: int
    topics: int
    stopped_early: bool
    reason: str


def find_mcap(path: Path) -> Path:
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such file or directory")
    if path.is_file():
        if path.suffix != ".mcap":
            raise BagError(f"{path}: not an MCAP file (expected a bag directory or .mcap)")
        return path
    mcaps = sorted(path.glob("*.mcap"))
    if not mcaps:
        raise BagError(f"{path}: not a bag (no .mcap file inside)")
    if len(mcaps) > 1:
        raise BagError(f"{path}: holds {len(mcaps)} .mcap files; repair one at a time")
    return mcaps[0]


def default_output(path: Path) -> Path:
    path = Path(path)
    base = path.parent / path.stem if path.is_file() else path
    return base.with_name(base.name + "-repaired")


def repair_bag(path: Path, output: Path | None = None,
               progress: Callable[[int, int], None] | None = None) -> RepairResult:
    """Recover every intact message of the MCAP in ``path`` into a new bag at ``output``."""
    mcap_path = find_mcap(Path(path))
    output = Path(output) if output else default_output(Path(path))
    if output.exists():
        raise BagError(f"{output}: already exists; remove it or pass another -o")
    with open(mcap_path, "rb") as f:
        if f.read(8) != MCAP_MAGIC:
            raise BagError(f"{mcap_path}: not an MCAP file (bad magic bytes)")
    total = mcap_path.stat().st_size

    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[tuple[int, int, bytes]] = []
    stopped_early, reason = False, "file complete"
    with open(mcap_path, "rb") as f:
        try:
            for record in StreamReader(f, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append((record.channel_id, record.log_time, record.data))
                    if progress and len(messages) % 2000 == 0:
                        progress(f.tell(), total)
        except Exception as exc:  # noqa: BLE001 - the damaged tail ends recovery, whatever it is
            stopped_early, reason = True, f"stopped at damaged or incomplete record: {exc}"
    if progress:
        progress(total, total)

    store = get_typestore(Stores.ROS2_JAZZY)
    for schema in schemas.values():
        if schema.name not in store.fielddefs:
            try:
                store.register(get_types_from_msg(schema.data.decode(), schema.name))
            except Exception as exc:  # noqa: BLE001
                raise BagError(f"{mcap_path}: schema {schema.name} cannot be parsed: {exc}") from None

    custom = _trial_custom_data(messages, channels, schemas, store)
    writer = TrialBagWriter(output, store, custom_data=custom)
    try:
        used = {cid for cid, _, _ in messages}
        for cid in sorted(used):
            ch = channels.get(cid)
            if ch is None:
                raise BagError(f"{mcap_path}: message on unknown channel id {cid}")
            writer.add_topic(ch.topic, schemas[ch.schema_id].name)
        for cid, log_time, data in messages:
            writer.write(channels[cid].topic, log_time, data)
    finally:
        writer.close()
    return RepairResult(mcap_path, output, len(messages), len({channels[c].topic for c in used}),
                        stopped_early, reason)


def _trial_custom_data(messages, channels, schemas, store) -> dict[str, str]:
    for cid, _, data in messages:
        ch = channels.get(cid)
        if ch and schemas.get(ch.schema_id) and schemas[ch.schema_id].name == TRIAL_INFO_TYPE:
            info = store.deserialize_cdr(data, TRIAL_INFO_TYPE)
            return custom_data_from_info(info)
    return {}
