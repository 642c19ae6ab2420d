"""Closed-form synthetic signals for the processing tests (built independently of the core).

Gait: each stance is F(τ) = A [sin(πτ) + b sin(3πτ)], τ = (t − t_hs)/T_c ∈ [0, 1], an
M-shaped curve with peaks near τ ≈ 0.23 / 0.77 and a trough at τ = 0.5. Heel strikes
alternate left/right every step period T. Its integral is A T_c (2/π)(1 + b/3), so choosing
A = W T / (T_c (2/π)(1 + b/3)) makes the mean total force of both feet exactly W over whole
strides (and each foot W/2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

G = 9.80665


@dataclass(frozen=True)
class Gait:
    mass_kg: float = 75.0
    pacing_hz: float = 1.87
    contact_s: float = 0.64
    hump: float = 0.25
    first_heel_strike_s: float = 0.3
    n_steps: int = 16

    @property
    def weight_n(self) -> float:
        return self.mass_kg * G

    @property
    def step_s(self) -> float:
        return 1.0 / self.pacing_hz

    @property
    def amplitude_n(self) -> float:
        return self.weight_n * self.step_s / (self.contact_s * (2 / np.pi) * (1 + self.hump / 3))

    def heel_strikes_s(self) -> np.ndarray:
        return self.first_heel_strike_s + self.step_s * np.arange(self.n_steps)

    def stance(self, tau: np.ndarray) -> np.ndarray:
        inside = (tau >= 0) & (tau <= 1)
        f = self.amplitude_n * (np.sin(np.pi * tau) + self.hump * np.sin(3 * np.pi * tau))
        return np.where(inside, f, 0.0)

    def foot_forces(self, t: np.ndarray) -> np.ndarray:
        """(n, 2) left/right force; step k is left for even k."""
        out = np.zeros((t.size, 2))
        for k, ths in enumerate(self.heel_strikes_s()):
            out[:, k % 2] += self.stance((t - ths) / self.contact_s)
        return out


def footprint(rows: int, cols: int) -> np.ndarray:
    """Positive spatial weight of each sensel (sums to 1): an ellipse-ish sole."""
    r = (np.arange(rows) + 0.5) / rows - 0.5
    c = (np.arange(cols) + 0.5) / cols - 0.5
    w = np.clip(1.0 - (2 * r[:, None]) ** 2 * 0.6 - (2 * c[None, :]) ** 2 * 0.8, 0.05, None)
    return w / w.sum()


def insole_frames(force_n: np.ndarray, raw_per_n: float, pretension_per_sensel: float, rows: int = 20, cols: int = 8,
                  dead_rows: tuple[int, ...] = ()) -> np.ndarray:
    """uint8 frames whose raw sum is ≈ raw_per_n·F + rows·cols·pretension_per_sensel."""
    p = footprint(rows, cols)
    frames = force_n[:, None, None] * raw_per_n * p[None] + pretension_per_sensel
    frames = np.clip(np.round(frames), 0, 255).astype(np.uint8)
    for r in dead_rows:
        frames[:, r, :] = 0
    return frames
