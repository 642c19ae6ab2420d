"""Walking forces: Fourier design-code models and discrete footfalls.

G(t) = W_p [1 + Σ_k DLF_k cos(2π k f_w t + φ_k)] (thesis eq 2.1) with the DLF sets of
thesis Table 6.2; discrete footfall forces placed at the foot positions (eq 6.17–6.18).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .errors import ConfigurationError, require_positive

GRAVITY_M_S2 = 9.81

DLF_SETS: dict[str, Callable[[float], np.ndarray]] = {
    # Thesis Table 6.2, harmonics k = 1, 2, ... as functions of the pacing frequency f_w (Hz).
    "young": lambda fw: np.array([min(0.41 * (fw - 0.95), 0.56), 0.069 + 0.0056 * fw,
                                  0.033 + 0.0064 * fw, 0.013 + 0.0065 * fw]),
    "iso10137": lambda fw: np.array([0.37 * (fw - 1.0), 0.1, 0.06, 0.06, 0.06]),
    "brownjohn": lambda fw: np.array([0.37 * fw - 0.42, 0.053, 0.042, 0.041, 0.027, 0.018]),
    "kerr": lambda fw: np.array([-0.26 * fw**3 + 1.32 * fw**2 - 1.76 * fw + 0.76,
                                 0.07, 0.05, 0.05]),
}


def dynamic_load_factors(dlf_set: str, pacing_hz: float) -> np.ndarray:
    """DLF_k, k = 1.., of a design-code set (thesis Table 6.2) at pacing frequency f_w."""
    key = str(dlf_set).lower()
    if key not in DLF_SETS:
        raise ConfigurationError(
            f"dlf_set {dlf_set!r} is unknown; choose one of {sorted(DLF_SETS)}"
        )
    return DLF_SETS[key](require_positive("pacing_hz", pacing_hz))


def fourier_walking_force(t_s: np.ndarray, weight_n: float, pacing_hz: float,
                          dlf_set: str = "young", phases: np.ndarray | None = None) -> np.ndarray:
    """G(t) = W_p [1 + Σ_k DLF_k cos(2π k f_w t + φ_k)], N (thesis eq 2.1, Table 6.2).

    phases: φ_k in rad, one per harmonic of the set (default all zero).
    """
    require_positive("weight_n", weight_n)
    dlf = dynamic_load_factors(dlf_set, pacing_hz)
    phi = _phases(phases, dlf.size)
    t = np.asarray(t_s, dtype=float)
    k = np.arange(1, dlf.size + 1)
    harmonics = np.cos(2 * np.pi * pacing_hz * np.multiply.outer(t, k) + phi) @ dlf
    return weight_n * (1.0 + harmonics)


def fourier_force_from_phase(walk_phase_rad: np.ndarray, weight_n: float, pacing_hz: float,
                             dlf_set: str = "young", phases: np.ndarray | None = None) -> np.ndarray:
    """Eq 2.1 written with an accumulated walking phase θ(t) = ∫ 2π f_w dt instead of 2π f_w t.

    Lets the pacing frequency change between blocks without a jump in the force.
    """
    require_positive("weight_n", weight_n)
    dlf = dynamic_load_factors(dlf_set, pacing_hz)
    phi = _phases(phases, dlf.size)
    k = np.arange(1, dlf.size + 1)
    return weight_n * (1.0 + np.cos(np.multiply.outer(np.asarray(walk_phase_rad, float), k) + phi) @ dlf)


def discrete_footfall_columns(t_s: np.ndarray, step_start_s: np.ndarray, step_duration_s: np.ndarray,
                              step_position_m: np.ndarray, step_force: Callable[[int, np.ndarray], np.ndarray],
                              ) -> tuple[np.ndarray, np.ndarray]:
    """Force and position columns of alternating feet (thesis eq 6.17–6.18).

    Footstep k acts at its fixed position x_k while H[t − τ_k] − H[t − τ_k − Δτ_k] = 1.
    Even-numbered steps go in column 0 (one foot), odd ones in column 1 (the other foot),
    so consecutive steps may overlap in double support. step_force(k, t_local_s) gives
    the GRF of step k at times since its start. Returns (force_n, position_m), each
    (n, 2), position NaN where the foot carries no load — the WalkerBlock layout.
    """
    t = np.asarray(t_s, dtype=float)
    starts = np.asarray(step_start_s, float)
    durations = np.asarray(step_duration_s, float)
    xs = np.asarray(step_position_m, float)
    if not (starts.shape == durations.shape == xs.shape):
        raise ConfigurationError("step_start_s, step_duration_s and step_position_m must have one entry per step")
    force = np.zeros((t.size, 2))
    pos = np.full((t.size, 2), np.nan)
    for k, (tau, dtau, xk) in enumerate(zip(starts, durations, xs)):
        active = (t >= tau) & (t < tau + dtau)
        col = k % 2
        if np.any(active & np.isfinite(pos[:, col])):
            raise ConfigurationError(f"step {k} overlaps step {k - 2} of the same foot; check step timing")
        force[active, col] = step_force(k, t[active] - tau)
        pos[active, col] = xk
    return force, pos


def _phases(phases: np.ndarray | None, n: int) -> np.ndarray:
    if phases is None:
        return np.zeros(n)
    phi = np.asarray(phases, dtype=float).ravel()
    if phi.size < n:
        phi = np.concatenate([phi, np.zeros(n - phi.size)])
    return phi[:n]
