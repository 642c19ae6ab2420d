"""Pedestrian parameters: single SMD walkers and the calibrated MSMD of thesis 7.5."""
from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ConfigurationError, require_non_negative, require_positive


@dataclass(frozen=True)
class PedestrianParams:
    """A walker as a spring-mass-damper: mass (kg), natural frequency (Hz), damping ratio.

    MM uses only mass_kg; MF uses none of them.
    """

    mass_kg: float
    frequency_hz: float = 2.2
    damping_ratio: float = 0.3

    def __post_init__(self) -> None:
        require_positive("PedestrianParams.mass_kg", self.mass_kg)
        require_positive("PedestrianParams.frequency_hz", self.frequency_hz)
        require_non_negative("PedestrianParams.damping_ratio", self.damping_ratio)

    @property
    def stiffness_n_m(self) -> float:
        """k_p = m_p ω_p² (thesis 7.3.2)."""
        return self.mass_kg * (2 * math.pi * self.frequency_hz) ** 2

    @property
    def damping_n_s_m(self) -> float:
        """c_p = 2 m_p ξ_p ω_p (thesis 7.3.2)."""
        return 2 * self.mass_kg * self.damping_ratio * 2 * math.pi * self.frequency_hz

    @property
    def weight_n(self) -> float:
        from .forces import GRAVITY_M_S2
        return self.mass_kg * GRAVITY_M_S2


def resonant_harmonic(bridge_frequency_hz: float, low_hz: float = 1.6, high_hz: float = 2.4) -> int:
    """Harmonic k with f_b ∈ [1.6k, 2.4k] (thesis 7.5.1); the nearest k if none fits."""
    fb = require_positive("bridge_frequency_hz", bridge_frequency_hz)
    candidates = [k for k in range(1, 20) if low_hz * k <= fb <= high_hz * k]
    if candidates:
        return candidates[0]
    return max(1, int(round(fb / (0.5 * (low_hz + high_hz)))))


def calibrated_damping_ratio(mass_kg: float) -> float:
    """ξ_p = 0.38 ln(m_p) − 1.42, m_p in kg (thesis eq 7.17)."""
    xi = 0.38 * math.log(require_positive("mass_kg", mass_kg)) - 1.42
    if xi <= 0:
        raise ConfigurationError(
            f"mass_kg={mass_kg} gives a non-positive calibrated damping (eq 7.17 holds for 44–152 kg)"
        )
    return xi


def calibrated_msmd(mass_kg: float, bridge_frequency_hz: float) -> PedestrianParams:
    """The calibrated MSMD of thesis 7.5: m_p = subject mass, f_p = f_b/k, ξ_p from eq 7.17."""
    k = resonant_harmonic(bridge_frequency_hz)
    return PedestrianParams(mass_kg=mass_kg, frequency_hz=bridge_frequency_hz / k,
                            damping_ratio=calibrated_damping_ratio(mass_kg))
