"""Load-cell channel health: a dead cell reads a constant while the deck is loaded/moving."""
from __future__ import annotations

import numpy as np


def dead_channels(cells_n: np.ndarray, min_samples: int = 5) -> list[int]:
    """Columns that are exactly constant (or all NaN) in a block while another column varies.

    A real cell always shows noise and the deck's vibration; an unplugged or saturated
    amplifier holds one value. With every column constant nothing can be concluded.
    """
    c = np.asarray(cells_n, dtype=float)
    if c.ndim != 2 or c.shape[0] < min_samples:
        return []
    finite = np.isfinite(c)
    all_nan = ~finite.any(axis=0)
    spread = np.where(finite, c, -np.inf).max(axis=0) - np.where(finite, c, np.inf).min(axis=0)
    spread = np.where(all_nan, 0.0, spread)
    varying = spread > 0
    if not varying.any():
        return []
    return [j for j in range(c.shape[1]) if not varying[j] and not all_nan[j]]
