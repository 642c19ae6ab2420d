"""On-bridge window from the trigger channel (docs/CONTRACTS.md, thesis Fig 4.6).

The line idles at 0 V, sits at 5 V from the trial start and carries short 10 V pulses when
the walker steps on and off the bridge. The rising edge of the first pulse opens the
on-bridge window, the rising edge of the second closes it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import SignalError

PULSE_THRESHOLD_V = 7.5
TRIAL_THRESHOLD_V = 2.5


@dataclass(frozen=True)
class OnBridgeWindow:
    """Sample indices of the on-bridge marks; None where the mark was not seen."""

    on_index: int | None
    off_index: int | None

    def mask(self, first_index: int, n: int) -> np.ndarray:
        """Per-sample on-bridge flag for samples first_index … first_index+n−1."""
        idx = np.arange(first_index, first_index + n)
        if self.on_index is None:
            return np.zeros(n, dtype=bool)
        off = np.iinfo(np.int64).max if self.off_index is None else self.off_index
        return (idx >= self.on_index) & (idx < off)


@dataclass
class TriggerTracker:
    """Finds the on/off-bridge pulses block by block (state carried between blocks).

    Attributes:
        pulse_threshold_v: level separating the 5 V trial level from the 10 V pulses.
    """

    pulse_threshold_v: float = PULSE_THRESHOLD_V
    on_index: int | None = None
    off_index: int | None = None
    trial_level_seen: bool = False
    _high: bool = field(default=False, repr=False)

    def update(self, trigger_v: np.ndarray, first_index: int) -> np.ndarray:
        """Feed one block; returns the per-sample on-bridge flag. NaN samples keep the state."""
        v = np.asarray(trigger_v, dtype=float).reshape(-1)
        finite = np.isfinite(v)
        if np.any(finite & (v > TRIAL_THRESHOLD_V)):
            self.trial_level_seen = True
        high = np.where(finite, v > self.pulse_threshold_v, False)
        prev = np.concatenate([[self._high], high[:-1]]) if v.size else high
        rising = np.flatnonzero(high & ~prev)
        for k in rising:
            self._mark(int(first_index + k))
        if v.size:
            self._high = bool(high[-1]) if finite[-1] else self._high
        return self.window.mask(first_index, v.size)

    def _mark(self, index: int) -> None:
        if self.on_index is None:
            self.on_index = index
        elif self.off_index is None:
            self.off_index = index

    @property
    def window(self) -> OnBridgeWindow:
        return OnBridgeWindow(self.on_index, self.off_index)

    def reset(self) -> None:
        self.on_index = self.off_index = None
        self.trial_level_seen = False
        self._high = False


def on_bridge_window(trigger_v: np.ndarray, pulse_threshold_v: float = PULSE_THRESHOLD_V) -> OnBridgeWindow:
    """On-bridge window of a whole trial from its trigger channel (index 0 = trigger)."""
    v = np.asarray(trigger_v, dtype=float)
    if v.ndim != 1:
        raise SignalError(f"on_bridge_window: trigger_v must be 1-D, got shape {v.shape}")
    tracker = TriggerTracker(pulse_threshold_v=pulse_threshold_v)
    tracker.update(v, 0)
    return tracker.window


def on_bridge_from_force(walker_force_n: np.ndarray, threshold_n: float) -> OnBridgeWindow:
    """Fallback window from the load cells: first to last sample with walker force ≥ threshold."""
    g = np.asarray(walker_force_n, dtype=float)
    above = np.flatnonzero(np.isfinite(g) & (g >= threshold_n))
    if above.size == 0:
        return OnBridgeWindow(None, None)
    return OnBridgeWindow(int(above[0]), int(above[-1]) + 1)
