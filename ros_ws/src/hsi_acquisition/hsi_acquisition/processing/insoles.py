"""In-shoe pressure insoles: raw sums, calibration, swing-phase zeroing, sensor health.

Thesis 4.2.3 / 5.3.4. Each 8-bit sensel reads 0–255; the frame's raw sum is proportional
to the foot force once calibrated. Calibration is per trial from the subject's weight:
over whole gait cycles the mean vertical force of both feet together equals the body
weight (no net vertical acceleration), so factor = mean raw total / W ("walk calibration").
Lacing pre-tensions the insole, so each foot reads a non-zero offset while in the air;
it is zeroed from its swing phase. A sensel at 255 is saturated; rows that never respond
while the foot is loaded are dead (sensor damage).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SignalError, require_positive

SATURATION_RAW = 255
STANDARD_GRAVITY_M_S2 = 9.80665


def raw_sum(frames: np.ndarray) -> np.ndarray:
    """Raw count sum of every frame of a (n, rows, cols) insole block."""
    f = np.asarray(frames)
    if f.ndim != 3:
        raise SignalError(f"raw_sum: insole frames must be (n, rows, cols), got shape {f.shape}")
    return f.reshape(f.shape[0], -1).sum(axis=1, dtype=np.int64).astype(float)


def swing_offset_raw(raw: np.ndarray, swing_fraction: float = 0.1) -> float:
    """Pre-tension offset of one foot: mean of the lowest ``swing_fraction`` of raw sums.

    A walking foot is in the air for ~40 % of a gait cycle, so the lowest 10 % of samples of
    a stretch that is mostly walking (standing phases included) are all swing phase.
    """
    r = np.asarray(raw, dtype=float)
    r = r[np.isfinite(r)]
    if r.size == 0:
        raise SignalError("swing_offset_raw: no finite raw sums to find a swing phase in")
    if not 0.0 < swing_fraction <= 1.0:
        raise SignalError(f"swing_offset_raw: swing_fraction must be in (0, 1], got {swing_fraction}")
    k = max(1, int(np.floor(swing_fraction * r.size)))
    return float(np.mean(np.partition(r, k - 1)[:k]))


def zeroed(raw: np.ndarray, offset_raw: float) -> np.ndarray:
    """Raw sums with the swing-phase offset removed, clipped at 0 (a foot cannot pull)."""
    return np.maximum(np.asarray(raw, dtype=float) - float(offset_raw), 0.0)


def stride_mean_raw(zeroed_raw: np.ndarray, heel_strikes: np.ndarray, max_stride_samples: int) -> tuple[float, int]:
    """Mean zeroed raw sum of one foot over its whole strides (heel strike to heel strike).

    Strides longer than ``max_stride_samples`` (standing, turning) are left out, so only
    steady walking enters. Returns (mean raw, number of strides used).
    """
    r = np.asarray(zeroed_raw, dtype=float)
    hs = np.sort(np.asarray(heel_strikes, dtype=int))
    total, count, strides = 0.0, 0, 0
    for a, b in zip(hs[:-1], hs[1:]):
        if b - a > max_stride_samples or b > r.size:
            continue
        seg = r[a:b]
        if not np.all(np.isfinite(seg)):
            continue
        total += float(seg.sum())
        count += int(seg.size)
        strides += 1
    if strides == 0:
        return float("nan"), 0
    return total / count, strides


def walk_calibration(mean_raw_left: float, mean_raw_right: float, weight_n: float, per_foot: bool = True) -> tuple[float, float]:
    """Walk calibration factors (left, right), raw counts per newton.

    Over whole strides the two feet together carry the body weight on average; with a
    symmetric gait each foot carries W/2, which calibrates each insole on its own
    (insoles differ in sensitivity). ``per_foot=False`` gives one shared factor such that
    the calibrated mean total equals W.

    Args:
        mean_raw_left, mean_raw_right: stride-mean zeroed raw sums (:func:`stride_mean_raw`).
        weight_n: subject weight W = m g, N.
    """
    w = require_positive("subject weight_n", weight_n, "N (set subject_mass_kg)")
    if not (mean_raw_left > 0 and mean_raw_right > 0):
        raise SignalError(
            "walk_calibration: an insole shows no load over its strides; check insole cables and that the subject walked"
        )
    if per_foot:
        return float(mean_raw_left / (w / 2.0)), float(mean_raw_right / (w / 2.0))
    shared = float((mean_raw_left + mean_raw_right) / w)
    return shared, shared


def step_calibration(zeroed_foot: np.ndarray, weight_n: float, single_stance: slice) -> float:
    """Step calibration factor, raw counts per newton, for one foot.

    The subject stands on that foot alone over ``single_stance``, so it carries W.
    """
    w = require_positive("subject weight_n", weight_n, "N (set subject_mass_kg)")
    r = np.asarray(zeroed_foot, dtype=float)[single_stance]
    r = r[np.isfinite(r)]
    if r.size == 0 or not np.mean(r) > 0:
        raise SignalError("step_calibration: the foot is unloaded in the single-stance window")
    return float(np.mean(r) / w)


def to_newtons(zeroed_raw: np.ndarray, raw_per_n: float) -> np.ndarray:
    """Calibrated foot force, N."""
    return np.asarray(zeroed_raw, dtype=float) / require_positive("raw_per_n", raw_per_n, "raw counts per N")


def saturation_pressure_pa(raw_per_n: float, sensel_area_m2: float, saturation_raw: int = SATURATION_RAW) -> float:
    """Pressure at which a sensel reads ``saturation_raw``, Pa.

    One raw count is 1/raw_per_n newtons on one sensel, so p_sat = 255/(raw_per_n · A).
    Tracked across trials: a drift means a degrading sensor (thesis Fig 4.11, 5.14).
    """
    return float(saturation_raw) / (
        require_positive("raw_per_n", raw_per_n, "raw counts per N")
        * require_positive("sensel_area_m2", sensel_area_m2, "m²")
    )


def saturated_share(frames: np.ndarray, saturation_raw: int = SATURATION_RAW) -> np.ndarray:
    """Share of sensels at the saturation count, per frame (0–1)."""
    f = np.asarray(frames)
    if f.ndim != 3:
        raise SignalError(f"saturated_share: insole frames must be (n, rows, cols), got shape {f.shape}")
    flat = f.reshape(f.shape[0], -1)
    return (flat >= saturation_raw).mean(axis=1)


@dataclass
class RowActivity:
    """Per-row response record of one insole, accumulated over loaded frames.

    Attributes:
        row_max: largest raw value seen in each row while the foot was loaded.
        loaded_frames: frames counted (foot loaded).
    """

    row_max: np.ndarray
    loaded_frames: int = 0

    @classmethod
    def empty(cls, rows: int) -> "RowActivity":
        return cls(row_max=np.zeros(rows, dtype=np.int64))

    def add(self, frames: np.ndarray, loaded: np.ndarray) -> None:
        f = np.asarray(frames)
        sel = f[np.asarray(loaded, dtype=bool)]
        if sel.shape[0] == 0:
            return
        if sel.shape[1] != self.row_max.size:
            raise SignalError(f"RowActivity: frames have {sel.shape[1]} rows, expected {self.row_max.size}")
        self.row_max = np.maximum(self.row_max, sel.max(axis=(0, 2)).astype(np.int64))
        self.loaded_frames += int(sel.shape[0])


def dead_rows(activity: RowActivity, min_loaded_frames: int = 50) -> np.ndarray:
    """Indices of rows that never responded although rows on both sides did.

    A row at the heel or toe end may legitimately see little load, but a silent row
    *between* responding rows means broken sensels (thesis 4.2.3).
    """
    if activity.loaded_frames < min_loaded_frames:
        return np.zeros(0, dtype=int)
    active = activity.row_max > 0
    if not active.any():
        return np.zeros(0, dtype=int)
    first, last = np.flatnonzero(active)[[0, -1]]
    inside = np.arange(first, last + 1)
    return inside[~active[inside]]
