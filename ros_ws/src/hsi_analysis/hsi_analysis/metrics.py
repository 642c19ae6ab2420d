"""Response metrics of the mid-span acceleration (thesis 4.3.2, 6.4.1; SPEC §6).

a_max of the filtered acceleration, the maximum 1-s running RMS, the envelope, and the Sétra
comfort class (thesis Table 4.2). ``max_abs``, ``max_running_rms`` and ``envelope`` are the
model library's (``hsi_model.metrics``) so measured and predicted responses are measured alike.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np
from scipy.signal import butter, sosfiltfilt

from hsi_model.metrics import envelope, max_abs, max_running_rms

from .errors import require

__all__ = ["AccelerationFilter", "ComfortClass", "ResponseMetrics", "comfort_class",
           "envelope", "filter_acceleration", "max_abs", "max_running_rms", "response_metrics",
           "filter_for_bridge"]


@dataclass(frozen=True)
class AccelerationFilter:
    """Zero-phase Butterworth filter of the mid-span acceleration.

    ``kind`` "bandpass" (Monash: 5–6 Hz, thesis 6.4.1), "lowpass" (Warwick: 10 Hz, thesis
    4.3.2) or "none"; ``order`` of the Butterworth design (applied forward and backward, so the
    magnitude response is squared and the phase is zero).
    """

    kind: str = "none"
    low_hz: float = 0.0
    high_hz: float = 0.0
    order: int = 4

    def __post_init__(self) -> None:
        require(self.kind in ("bandpass", "lowpass", "none"), "AccelerationFilter.kind",
                f"got {self.kind!r}", "use 'bandpass', 'lowpass' or 'none'")
        if self.kind == "bandpass":
            require(0 < self.low_hz < self.high_hz, "AccelerationFilter.low_hz/high_hz",
                    f"got {self.low_hz}–{self.high_hz} Hz", "use 0 < low_hz < high_hz")
        if self.kind == "lowpass":
            require(self.high_hz > 0, "AccelerationFilter.high_hz", f"got {self.high_hz}",
                    "give the cut-off frequency in Hz")


def filter_for_bridge(preset_name: str) -> AccelerationFilter:
    """The thesis' offline filter for each reference bridge."""
    if preset_name.lower() == "monash":
        return AccelerationFilter("bandpass", 5.0, 6.0)
    if preset_name.lower() == "warwick":
        return AccelerationFilter("lowpass", 0.0, 10.0)
    return AccelerationFilter("none")


def filter_acceleration(acceleration_m_s2: np.ndarray, fs_hz: float,
                        spec: AccelerationFilter) -> np.ndarray:
    """Apply ``spec`` with zero phase (scipy ``sosfiltfilt``) along the first axis."""
    a = np.asarray(acceleration_m_s2, dtype=float)
    if spec.kind == "none":
        return a.copy()
    nyquist = 0.5 * fs_hz
    require(spec.high_hz < nyquist, "AccelerationFilter.high_hz",
            f"{spec.high_hz} Hz is above Nyquist ({nyquist} Hz)", "lower the cut-off")
    if spec.kind == "bandpass":
        sos = butter(spec.order, [spec.low_hz, spec.high_hz], btype="bandpass", fs=fs_hz,
                     output="sos")
    else:
        sos = butter(spec.order, spec.high_hz, btype="lowpass", fs=fs_hz, output="sos")
    # even extension over up to 3 s keeps the slow ring of a narrow band-pass out of the
    # record ends (the default short odd padding biases free-decay damping near the end)
    padlen = min(int(3.0 * fs_hz), a.shape[0] - 1)
    return sosfiltfilt(sos, a, axis=0, padtype="even", padlen=padlen)


class ComfortClass(str, Enum):
    """Sétra comfort classes by maximum vertical acceleration (thesis Table 4.2)."""

    CL1 = "CL1"  # maximum comfort, < 0.5 m/s²
    CL2 = "CL2"  # medium, 0.5–1.0 m/s²
    CL3 = "CL3"  # minimum, 1.0–2.5 m/s²
    CL4 = "CL4"  # unacceptable, > 2.5 m/s²


COMFORT_LIMITS_M_S2 = (0.5, 1.0, 2.5)


def comfort_class(a_max_m_s2: float) -> ComfortClass:
    """Sétra class of a peak acceleration; a value on a limit belongs to the class above."""
    require(np.isfinite(a_max_m_s2) and a_max_m_s2 >= 0, "a_max_m_s2", f"got {a_max_m_s2}",
            "pass a finite peak acceleration >= 0 m/s²")
    index = int(np.searchsorted(COMFORT_LIMITS_M_S2, a_max_m_s2, side="right"))
    return list(ComfortClass)[index]


@dataclass(frozen=True)
class ResponseMetrics:
    """a_max (m/s²), max 1-s RMS (m/s²) and comfort class of one acceleration history."""

    a_max_m_s2: float
    max_rms_1s_m_s2: float
    comfort_class: ComfortClass

    def to_dict(self) -> dict:
        return {"a_max_m_s2": self.a_max_m_s2, "max_rms_1s_m_s2": self.max_rms_1s_m_s2,
                "comfort_class": self.comfort_class.value}


def response_metrics(acceleration_m_s2: np.ndarray, fs_hz: float,
                     rms_window_s: float = 1.0) -> ResponseMetrics:
    """Metrics of an (already filtered) acceleration history."""
    a = np.asarray(acceleration_m_s2, dtype=float)
    require(a.ndim == 1 and a.size > 0, "acceleration_m_s2", f"shape {a.shape}",
            "pass one 1-D acceleration history")
    peak = float(max_abs(a))
    return ResponseMetrics(a_max_m_s2=peak,
                           max_rms_1s_m_s2=float(max_running_rms(a, fs_hz, window_s=rms_window_s)),
                           comfort_class=comfort_class(peak))
