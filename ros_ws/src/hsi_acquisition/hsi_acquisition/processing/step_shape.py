"""Shape of one footstep's vertical force: heel peak, mid-stance trough, toe-off peak.

Used by both the insole footstep detector and the force-plate full-contact check, so both
read the same M-shaped curve the same way (thesis 5.4, eq 5.8).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks


@dataclass(frozen=True)
class StepShape:
    """Peaks and trough of one step, as offsets from the step's first sample.

    Attributes:
        peak1: offset of the first (heel-strike) peak Gmax1, or None.
        trough: offset of the mid-stance minimum Gmin, or None.
        peak2: offset of the second (toe-off) peak Gmax2, or None.
        peak1_n, trough_n, peak2_n: forces there, N (NaN when absent).
    """

    peak1: int | None
    trough: int | None
    peak2: int | None
    peak1_n: float
    trough_n: float
    peak2_n: float

    @property
    def two_peaks(self) -> bool:
        """Gmax1 > Gmin < Gmax2 (eq 5.8) with the trough strictly between the peaks."""
        if self.peak1 is None or self.peak2 is None or self.trough is None:
            return False
        return self.peak1 < self.trough < self.peak2 and self.peak1_n > self.trough_n < self.peak2_n


def step_shape(force_n: np.ndarray, min_prominence_fraction: float = 0.05) -> StepShape:
    """Locate Gmax1, Gmin, Gmax2 of one stance-phase force curve.

    The two most prominent interior maxima are the peaks (in time order) and the minimum
    between them the trough. A curve with a single clear maximum gets that as peak1 and no
    trough/peak2, which is what a partial (heel-only or toe-only) step looks like.
    """
    f = np.asarray(force_n, dtype=float)
    nan = float("nan")
    if f.size < 3 or not np.any(np.isfinite(f)):
        return StepShape(None, None, None, nan, nan, nan)
    f = np.where(np.isfinite(f), f, -np.inf)
    top = float(np.max(f))
    # Pad with the lowest value so a peak at the first/last sample still counts as a maximum.
    padded = np.concatenate([[min(0.0, f.min())], f, [min(0.0, f.min())]])
    idx, props = find_peaks(padded, prominence=max(min_prominence_fraction * abs(top), 1e-12))
    idx = idx - 1
    if idx.size == 0:
        k = int(np.argmax(f))
        return StepShape(k, None, None, float(f[k]), nan, nan)
    if idx.size == 1:
        k = int(idx[0])
        return StepShape(k, None, None, float(f[k]), nan, nan)
    best = np.sort(idx[np.argsort(props["prominences"])[-2:]])
    p1, p2 = int(best[0]), int(best[1])
    tr = p1 + int(np.argmin(f[p1 : p2 + 1]))
    return StepShape(p1, tr, p2, float(f[p1]), float(f[tr]), float(f[p2]))
