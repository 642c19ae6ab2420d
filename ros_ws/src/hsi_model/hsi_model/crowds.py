"""Crowds of walkers: deterministic and seeded random generators (thesis 2.5.4–2.5.5)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError, require_positive
from .forces import GRAVITY_M_S2, dynamic_load_factors
from .pedestrians import PedestrianParams


@dataclass
class Crowd:
    """n walkers crossing at constant speed, each with its own SMD parameters and force.

    Arrays have one entry per walker: arrival_s (time of stepping on at x = 0),
    speed_m_s, pacing_hz, phase_rad (one phase for every harmonic of walker i).
    """

    pedestrians: list[PedestrianParams]
    arrival_s: np.ndarray
    speed_m_s: np.ndarray
    pacing_hz: np.ndarray
    phase_rad: np.ndarray
    dlf_set: str = "young"

    @property
    def size(self) -> int:
        return len(self.pedestrians)

    def positions(self, t_s: np.ndarray, span_m: float) -> np.ndarray:
        """(n_t, n) positions x_i = v_i (t − t_on,i) on the deck, NaN off it (eq 2.19–2.20)."""
        x = np.multiply.outer(np.asarray(t_s, float), np.ones(self.size)) - self.arrival_s
        x = x * self.speed_m_s
        return np.where((x >= 0) & (x <= span_m), x, np.nan)

    def forces(self, t_s: np.ndarray) -> np.ndarray:
        """(n_t, n) Fourier walking forces (eq 2.1), each at its own pacing and phase."""
        t = np.asarray(t_s, float)
        out = np.empty((t.size, self.size))
        for i, p in enumerate(self.pedestrians):
            dlf = dynamic_load_factors(self.dlf_set, float(self.pacing_hz[i]))
            k = np.arange(1, dlf.size + 1)
            arg = 2 * np.pi * self.pacing_hz[i] * np.multiply.outer(t - self.arrival_s[i], k) + self.phase_rad[i]
            out[:, i] = p.mass_kg * GRAVITY_M_S2 * (1 + np.cos(arg) @ dlf)
        return out

    def crossing_end_s(self, span_m: float) -> float:
        return float(np.max(self.arrival_s + span_m / self.speed_m_s))


def deterministic_crowd(n: int, pedestrian: PedestrianParams, speed_m_s: float = 1.25,
                        gap_m: float = 1.0, pacing_mean_hz: float = 1.96, pacing_sd_hz: float = 0.209,
                        seed: int = 0, dlf_set: str = "young") -> Crowd:
    """Identical walkers 1 m apart; pacing ~ N(1.96, 0.209) Hz, phase ~ U(0, 2π) (thesis 2.5.4)."""
    if int(n) < 1:
        raise ConfigurationError(f"n must be >= 1, got {n}")
    v = require_positive("speed_m_s", speed_m_s)
    rng = np.random.default_rng(seed)
    return Crowd([pedestrian] * int(n), np.arange(int(n)) * gap_m / v, np.full(int(n), v),
                 rng.normal(pacing_mean_hz, pacing_sd_hz, int(n)), rng.uniform(0, 2 * np.pi, int(n)),
                 dlf_set)


def random_crowd(n: int, seed: int = 0, mass_mean_kg: float = 73.85, mass_sd_kg: float = 15.68,
                 step_length_mean_m: float = 0.66, step_length_cov: float = 0.10,
                 pacing_mean_hz: float = 1.96, pacing_sd_hz: float = 0.209, mean_gap_m: float = 0.56,
                 frequency_range_hz: tuple[float, float] = (1.8, 3.5),
                 damping_range: tuple[float, float] = (0.2, 0.6), dlf_set: str = "young") -> Crowd:
    """Random crowd of thesis 2.5.5, seeded.

    Mass log-normal (mean 73.85, sd 15.68 kg); step length normal (0.66 m, CoV 10 %);
    pacing normal (1.96, 0.209 Hz), independent of step length; speed = step length × pacing;
    Poisson arrivals: gaps exponential with mean 0.56 m (converted to time with the mean speed);
    SMD frequency U(1.8, 3.5) Hz and damping U(0.2, 0.6).
    """
    if int(n) < 1:
        raise ConfigurationError(f"n must be >= 1, got {n}")
    rng = np.random.default_rng(seed)
    n = int(n)
    s2 = np.log(1 + (mass_sd_kg / mass_mean_kg) ** 2)
    mass = rng.lognormal(np.log(mass_mean_kg) - s2 / 2, np.sqrt(s2), n)
    step = rng.normal(step_length_mean_m, step_length_cov * step_length_mean_m, n)
    pacing = rng.normal(pacing_mean_hz, pacing_sd_hz, n)
    speed = np.clip(step * pacing, 0.3, None)
    gaps = rng.exponential(mean_gap_m, n)
    arrival = np.cumsum(gaps) / np.mean(speed) - gaps[0] / np.mean(speed)
    fp = rng.uniform(*frequency_range_hz, n)
    xi = rng.uniform(*damping_range, n)
    peds = [PedestrianParams(float(m), float(f), float(z)) for m, f, z in zip(mass, fp, xi)]
    return Crowd(peds, arrival, speed, pacing, rng.uniform(0, 2 * np.pi, n), dlf_set)
