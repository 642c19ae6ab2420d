"""Numerical equivalent moving force (EMF) by RM-plot matching (thesis 3.4.3, eq 3.30).

An RM plot is a response metric (e.g. the maximum 1-s RMS acceleration of a crossing)
against β = f_w / f_1. The method (thesis 3.4.3):
1. RM plot of the reference (MSMD) system, R_ref(β);
2. equivalent frequency f_eq = f_b β_max with β_max the β of the largest R_ref (the
   coupled resonance);
3. MF system at f_eq with damping ξ: choose ξ ∈ [ξ_min, ξ_max] minimising the RMS error
   E(ξ) = sqrt(Σ (R_mf(β_z; ξ, f_eq) − R_ref(β_z))² / n) (eq 3.30) by bisection on the
   peak: if max R_mf(ξ_mid) < max R_ref < max R_mf(ξ_min) keep [ξ_min, ξ_mid], else
   [ξ_mid, ξ_max]; stop when the best of the three errors is small or the interval is.
The simulators are passed in as callables, so the method works with any bridge model,
response metric or closed-form response.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import ConfigurationError, require_non_negative, require_positive
from .forces import fourier_walking_force
from .interface import WalkerBlock
from .metrics import max_running_rms
from .models import make_model

RmPlot = Callable[[float], np.ndarray]
"""ξ -> R_mf(β_z; ξ) at the fixed β grid of the reference RM plot."""


@dataclass(frozen=True)
class BisectionResult:
    damping_ratio: float
    error: float
    iterations: int


@dataclass(frozen=True)
class NumericalEmf:
    """ξ_eq^num and f_eq (Hz), the β grid, both RM plots and the eq 3.30 error."""

    damping_ratio: float
    frequency_hz: float
    beta_max: float
    betas: np.ndarray
    reference_rm: np.ndarray
    emf_rm: np.ndarray
    error: float
    iterations: int


def rm_error(mf_rm: np.ndarray, reference_rm: np.ndarray) -> float:
    """E = sqrt(Σ_z (R_mf(β_z) − R_ref(β_z))² / n) (thesis eq 3.30)."""
    a, b = np.asarray(mf_rm, float), np.asarray(reference_rm, float)
    if a.shape != b.shape or a.size == 0:
        raise ConfigurationError("RM plots must be computed at the same (non-empty) β grid")
    return float(np.sqrt(np.mean((a - b) ** 2)))


def bisect_equivalent_damping(reference_rm: np.ndarray, mf_rm: RmPlot, xi_min: float, xi_max: float,
                              rel_tol: float = 1e-3, xi_tol: float = 1e-6, max_iter: int = 60
                              ) -> BisectionResult:
    """ξ in [xi_min, xi_max] whose MF RM plot best matches reference_rm (thesis 3.4.3).

    rel_tol: stop when the best error is below rel_tol × max R_ref; xi_tol: stop when the
    interval is narrower than this.
    """
    lo, hi = require_non_negative("xi_min", xi_min), require_positive("xi_max", xi_max)
    if hi <= lo:
        raise ConfigurationError(f"xi_max ({hi}) must exceed xi_min ({lo})")
    ref = np.asarray(reference_rm, float)
    peak_ref = float(np.max(ref))
    r_lo = np.asarray(mf_rm(lo), float)
    r_hi = np.asarray(mf_rm(hi), float)
    best = min((rm_error(r_lo, ref), lo), (rm_error(r_hi, ref), hi))
    for it in range(1, max_iter + 1):
        mid = 0.5 * (lo + hi)
        r_mid = np.asarray(mf_rm(mid), float)
        best = min(best, (rm_error(r_mid, ref), mid))
        if best[0] <= rel_tol * peak_ref or hi - lo <= xi_tol:
            return BisectionResult(best[1], best[0], it)
        # More damping, lower peak: keep the half whose end peaks bracket the reference's.
        if np.max(r_mid) < peak_ref < np.max(r_lo):
            hi, r_hi = mid, r_mid
        else:
            lo, r_lo = mid, r_mid
    return BisectionResult(best[1], best[0], max_iter)


def numerical_equivalent_moving_force(betas: np.ndarray, reference: Callable[[float], float],
                                      moving_force: Callable[[float, float, float], float],
                                      bridge_frequency_hz: float, xi_min: float, xi_max: float,
                                      shift_frequency: bool = True, **bisection) -> NumericalEmf:
    """The three steps of thesis 3.4.3.

    reference(β) -> R_ref; moving_force(β, f_1 Hz, ξ) -> R_mf of the MF system whose first
    mode is at f_1 with damping ξ, walked at f_w = β f_b (f_b = bridge_frequency_hz).
    shift_frequency=False keeps f_eq = f_b (damping-only equivalence).
    """
    b = np.asarray(betas, float)
    if b.ndim != 1 or b.size == 0 or np.any(b <= 0):
        raise ConfigurationError("betas must be a non-empty 1-D array of positive frequency ratios")
    fb = require_positive("bridge_frequency_hz", bridge_frequency_hz)
    ref = np.array([reference(float(x)) for x in b])
    beta_max = float(b[np.argmax(ref)])
    f_eq = fb * beta_max if shift_frequency else fb

    def mf_rm(xi: float) -> np.ndarray:
        return np.array([moving_force(float(x), f_eq, xi) for x in b])

    res = bisect_equivalent_damping(ref, mf_rm, xi_min, xi_max, **bisection)
    emf = mf_rm(res.damping_ratio)
    return NumericalEmf(res.damping_ratio, f_eq, beta_max, b, ref, emf, rm_error(emf, ref), res.iterations)


def crossing_rms(bridge, kind: str, pacing_hz: float, speed_m_s: float, fs_hz: float,
                 pedestrian=None, output_x_m: float | None = None, dlf_set: str = "young",
                 window_s: float = 1.0) -> float:
    """Max running RMS (window_s, default 1 s) of the acceleration at output_x_m (default
    mid-span) for one walker crossing at speed_m_s with the code force at pacing_hz — the
    response metric of thesis 3.4.3. kind "MF" or "MSMD" (needs pedestrian)."""
    span = bridge.span_m
    t = np.arange(0.0, span / require_positive("speed_m_s", speed_m_s), 1.0 / fs_hz)
    x = speed_m_s * t
    weight = pedestrian.weight_n if pedestrian is not None else 700.0
    g = fourier_walking_force(t, weight, pacing_hz, dlf_set)
    out = span / 2 if output_x_m is None else output_x_m
    model = make_model(kind, bridge, [out], fs_hz, [pedestrian] if pedestrian is not None else None)
    acc = model.step(WalkerBlock(0, fs_hz, g[:, None], x[:, None])).acceleration_m_s2[:, 0]
    return float(max_running_rms(acc, fs_hz, window_s))
