"""Gather one synchronous set of device blocks (same first_index) from separate topics.

Devices publish on their own topics, so a block's pieces arrive in any order. A set is
released when every expected device has arrived, or — so one dead device cannot stall the
chain — when a later block is already complete and this one has waited ``max_wait_blocks``
(its missing devices are then absent and the processing marks them invalid). Sets are
released strictly in first_index order; a block older than the last released one is late
and reported, never reordered silently.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class BlockSet:
    first_index: int
    fs_hz: float
    devices: dict[str, np.ndarray] = field(default_factory=dict)
    insoles: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def names(self) -> set[str]:
        return set(self.devices) | set(self.insoles)


class BlockSynchronizer:
    def __init__(self, expected: tuple[str, ...], max_wait_blocks: int = 25) -> None:
        self.expected = set(expected)
        self.max_wait_blocks = max_wait_blocks
        self._pending: dict[int, BlockSet] = {}
        self._last_released: int | None = None
        self.late: list[tuple[str, int]] = []

    def add(self, name: str, first_index: int, fs_hz: float, array: np.ndarray,
            insole: bool = False) -> list[BlockSet]:
        if self._last_released is not None and first_index <= self._last_released:
            self.late.append((name, first_index))
            return []
        block = self._pending.setdefault(first_index, BlockSet(first_index, fs_hz))
        (block.insoles if insole else block.devices)[name] = array
        return self._release()

    def flush(self) -> list[BlockSet]:
        """Release everything pending (end of trial)."""
        out = [self._pending.pop(k) for k in sorted(self._pending)]
        if out:
            self._last_released = out[-1].first_index
        return out

    def reset(self) -> None:
        self._pending.clear()
        self._last_released = None
        self.late.clear()

    def _release(self) -> list[BlockSet]:
        out = []
        while self._pending:
            oldest = min(self._pending)
            complete = self.expected <= self._pending[oldest].names
            newer_complete = [k for k, b in self._pending.items()
                              if k > oldest and self.expected <= b.names]
            waited = len([k for k in self._pending if k > oldest])
            if complete or (newer_complete and waited >= self.max_wait_blocks):
                out.append(self._pending.pop(oldest))
                self._last_released = oldest
            else:
                break
        return out
