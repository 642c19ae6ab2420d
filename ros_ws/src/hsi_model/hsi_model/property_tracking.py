"""Tracking the coupled human–structure system properties (thesis 2.5.2, eq 2.108–2.115)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError
from .time_stepping import state_matrices


def system_properties(mass: np.ndarray, damping: np.ndarray, stiffness: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies f = |λ|/2π (Hz) and damping ratios ξ = −Re λ/|λ| of the state matrix A.

    One entry per complex-conjugate pair (Im λ > 0); overdamped real roots are dropped.
    """
    a, _ = state_matrices(mass, damping, stiffness)
    lam = np.linalg.eigvals(a)
    lam = lam[lam.imag > 0]
    mod = np.abs(lam)
    order = np.argsort(mod)
    lam, mod = lam[order], mod[order]
    return mod / (2 * np.pi), -lam.real / mod


@dataclass
class ModeTracker:
    """Follows one mode by the nearest (f, ξ%) pair from one time to the next (eq 2.112)."""

    frequency_hz: float
    damping_ratio: float

    def update(self, frequencies_hz: np.ndarray, damping_ratios: np.ndarray) -> tuple[float, float]:
        f = np.asarray(frequencies_hz, float)
        xi = np.asarray(damping_ratios, float)
        if f.size == 0:
            raise ConfigurationError("no oscillatory system mode to track")
        # ξ in percent so that both coordinates have similar magnitude (thesis 2.5.2).
        dist = np.hypot(f - self.frequency_hz, 100 * (xi - self.damping_ratio))
        j = int(np.argmin(dist))
        self.frequency_hz, self.damping_ratio = float(f[j]), float(xi[j])
        return self.frequency_hz, self.damping_ratio


def track_bridge_mode(model, positions_m: np.ndarray, speeds_m_s: np.ndarray | None = None,
                      mode: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """f(t), ξ(t) of a bridge mode of a coupled model for walker positions (n_times, n_walkers).

    Starts from the empty bridge's mode and follows it through the positions.
    """
    x = np.asarray(positions_m, float)
    if x.ndim == 1:
        x = x[:, None]
    tracker = bare_bridge_tracker(model.bridge, mode)
    out_f, out_xi = np.empty(x.shape[0]), np.empty(x.shape[0])
    for k in range(x.shape[0]):
        v = None if speeds_m_s is None else np.atleast_2d(speeds_m_s)[k % np.atleast_2d(speeds_m_s).shape[0]]
        f, xi = system_properties(*model.coupled_matrices(x[k], v))
        out_f[k], out_xi[k] = tracker.update(f, xi)
    return out_f, out_xi


def bare_bridge_tracker(bridge, mode: int = 1) -> ModeTracker:
    """A tracker started at mode `mode` of the empty bridge (t = 0 in thesis 2.5.2)."""
    f0, xi0 = system_properties(bridge.mass_matrix(), bridge.damping_matrix(), bridge.stiffness_matrix())
    if not 1 <= mode <= f0.size:
        raise ConfigurationError(f"mode must be in 1..{f0.size}, got {mode}")
    return ModeTracker(float(f0[mode - 1]), float(xi0[mode - 1]))
