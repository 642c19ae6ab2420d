"""One trial bag being written: rosbag2 v9, MCAP storage, zstd chunks, flushed on demand.

Wraps the rosbags ``Writer``. The rosbags MCAP writer keeps the open chunk in memory until
it reaches 1 MiB; for crash safety (SPEC §8) :meth:`TrialBagWriter.flush` closes the pending
chunk and pushes it to disk, so a reader that stream-reads an unclosed file (see
``repair.py``) recovers everything flushed.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.rosbag2.errors import WriterError
from rosbags.typesys.store import Typestore

from .errors import BagError
from .types import require_type


@dataclass
class BagStats:
    """What went into a bag so far."""
    messages: int = 0
    bytes: int = 0
    per_topic: dict[str, int] = field(default_factory=dict)


class TrialBagWriter:
    """A bag directory ``path`` (must not exist) holding ``metadata.yaml`` and one ``.mcap``."""

    def __init__(self, path: Path, typestore: Typestore, custom_data: dict[str, str] | None = None,
                 compress: bool = True) -> None:
        self.path = Path(path)
        self._typestore = typestore
        try:
            self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
            if compress:
                self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
            for key, value in (custom_data or {}).items():
                self._writer.set_custom_data(key, str(value))
            self._writer.open()
        except WriterError as exc:
            raise BagError(f"{self.path}: cannot create bag: {exc}") from None
        self._connections: dict[str, object] = {}
        self.stats = BagStats()
        self._unflushed = 0

    def set_custom_data(self, key: str, value: str) -> None:
        self._writer.set_custom_data(key, str(value))

    def has_topic(self, topic: str) -> bool:
        return topic in self._connections

    def add_topic(self, topic: str, msgtype: str, offered_qos: list | None = None) -> None:
        if topic in self._connections:
            return
        require_type(msgtype, self._typestore)
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=self._typestore, offered_qos_profiles=offered_qos or [])
        self.stats.per_topic[topic] = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        self._writer.write(self._connections[topic], int(timestamp_ns), data)
        self.stats.messages += 1
        self.stats.bytes += len(data)
        self.stats.per_topic[topic] += 1
        self._unflushed += 1

    def flush(self) -> None:
        """Close the pending MCAP chunk and push it to the disk."""
        if not self._unflushed:
            return
        storage = self._writer.storage
        if storage.chunk.bio.tell():
            storage.close_chunk()
        storage.bio.flush()
        os.fsync(storage.bio.fileno())
        self._unflushed = 0

    def close(self) -> None:
        """Write the MCAP summary and ``metadata.yaml``."""
        self._writer.close()
