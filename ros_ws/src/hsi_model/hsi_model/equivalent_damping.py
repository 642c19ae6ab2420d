"""Equivalent damping of the EMF model (SPEC §5, thesis 3.3, 3.4.3, eq 3.31).

The EMF model is a moving-force model whose bridge damping is raised to ξ_eq so that it
reproduces the response of the interacting (MSMD) system.
"""
from __future__ import annotations

import numpy as np

from .errors import ConfigurationError, require_non_negative, require_positive


def analytical_equivalent_damping(bridge_damping_ratio: float, mass_ratio: float,
                                  frequency_ratio: float, pedestrian_damping_ratio: float,
                                  pedestrian_to_bridge_frequency_ratio: float) -> float:
    """ξ_eq = sqrt(|D|² − (1 − r²)²) / (2r) of a stationary SMD on mode n (SPEC §5, thesis 3.3).

    mass_ratio μ = m_p φ_n(x_p)² with the mass-normalised mode shape (= m_p φ̃²/M_n);
    frequency_ratio r = k f_w / f_n; pedestrian_to_bridge_frequency_ratio α = f_p / f_n.
    H = (1 + 2iξ_p r/α) / (1 − (r/α)² + 2iξ_p r/α), D = 1 − r² + 2iξ_n r − μ r² H.
    """
    xi_n = require_non_negative("bridge_damping_ratio", bridge_damping_ratio)
    mu = require_non_negative("mass_ratio", mass_ratio)
    r = require_positive("frequency_ratio", frequency_ratio)
    xi_p = require_non_negative("pedestrian_damping_ratio", pedestrian_damping_ratio)
    alpha = require_positive("pedestrian_to_bridge_frequency_ratio", pedestrian_to_bridge_frequency_ratio)
    rho = r / alpha
    h = (1 + 2j * xi_p * rho) / (1 - rho**2 + 2j * xi_p * rho)
    d = 1 - r**2 + 2j * xi_n * r - mu * r**2 * h
    excess = abs(d) ** 2 - (1 - r**2) ** 2
    if excess < 0:
        raise ConfigurationError(
            "the SMD lowers |D| below the undamped value here (negative equivalent damping); "
            "ξ_eq is only defined where the walker adds damping — check frequency_ratio"
        )
    return float(np.sqrt(excess) / (2 * r))


def equivalent_damping_for_bridge(bridge, mode: int, pedestrian, pacing_hz: float,
                                  harmonic: int = 1, position_m: float | None = None) -> float:
    """ξ_eq of mode `mode` (1-based) of a modal bridge for a walker at position_m.

    Default position: the antinode of the mode (largest |φ̃|). μ = m_p φ̃(x_p)²/M_n.
    """
    if not hasattr(bridge, "modal_masses_kg"):
        bridge = bridge.to_modal()
    j = int(mode) - 1
    if not 0 <= j < bridge.n_dof:
        raise ConfigurationError(f"mode must be in 1..{bridge.n_dof}, got {mode}")
    if position_m is None:
        grid = np.linspace(0, bridge.span_m, 2001)
        position_m = float(grid[np.argmax(np.abs(bridge.shape(grid)[:, j]))])
    phi = float(bridge.shape(np.array([position_m]))[0, j])
    fn = float(bridge.frequencies_hz[j])
    mu = pedestrian.mass_kg * phi**2 / float(bridge.modal_masses_kg[j])
    return analytical_equivalent_damping(float(bridge.damping_ratios[j]), mu, harmonic * pacing_hz / fn,
                                         pedestrian.damping_ratio, pedestrian.frequency_hz / fn)


def crowd_equivalent_damping(bridge_damping_ratio: float, single_equivalent_damping: np.ndarray,
                             unit_mode_shape_at_walkers: np.ndarray) -> float:
    """ξ_c = ξ_b + Σ_i δ_i φ̃(x_i), δ_i = ξ_eq,i − ξ_b (thesis eq 3.31).

    unit_mode_shape_at_walkers: φ̃ scaled to 1 at the antinode, 0 for walkers off the bridge.
    """
    xi_b = require_non_negative("bridge_damping_ratio", bridge_damping_ratio)
    xi = np.atleast_1d(np.asarray(single_equivalent_damping, float))
    phi = np.nan_to_num(np.atleast_1d(np.asarray(unit_mode_shape_at_walkers, float)))
    if xi.shape != phi.shape:
        raise ConfigurationError("single_equivalent_damping and unit_mode_shape_at_walkers need one entry per walker")
    return float(xi_b + np.sum((xi - xi_b) * np.abs(phi)))
