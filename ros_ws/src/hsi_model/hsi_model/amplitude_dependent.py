"""Amplitude-dependent bridge damping and frequency, updated cycle by cycle (thesis 6.5.1).

Cycle n runs between consecutive response peaks a_p,n−1 and a_p,n; over it mode 1 is
q̈ + 2ξ_n ω_n q̇ + ω_n² q = F(t)/M (eq 6.15) with ξ_n, f_n read at amplitude a_p,n−1
from a free-decay table (linear interpolation, held constant beyond its ends).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import BlockError, ConfigurationError, require_positive
from .interface import ResponseBlock, WalkerBlock, as_walker_arrays
from .time_stepping import step_matrices


@dataclass(frozen=True)
class AmplitudeDependence:
    """ξ(a) and f(a) of mode 1 as a table over acceleration amplitude a (m/s²)."""

    amplitude_m_s2: np.ndarray
    damping_ratios: np.ndarray
    frequencies_hz: np.ndarray

    def __post_init__(self) -> None:
        a = np.asarray(self.amplitude_m_s2, float)
        if a.ndim != 1 or a.size < 1 or np.any(np.diff(a) <= 0):
            raise ConfigurationError("amplitude_m_s2 must be a strictly increasing 1-D table")
        for name in ("damping_ratios", "frequencies_hz"):
            if np.asarray(getattr(self, name)).shape != a.shape:
                raise ConfigurationError(f"{name} needs one value per amplitude_m_s2 entry")

    @classmethod
    def from_curve(cls, damping_of_a, frequency_of_a, max_amplitude_m_s2: float, n: int = 200):
        """Tabulate fitted curves ξ(a), f(a) on [0, max_amplitude_m_s2]."""
        a = np.linspace(0.0, require_positive("max_amplitude_m_s2", max_amplitude_m_s2), n)
        return cls(a, np.asarray(damping_of_a(a), float), np.asarray(frequency_of_a(a), float))

    def at(self, amplitude_m_s2: float) -> tuple[float, float]:
        """(ξ, f_Hz) at the given amplitude."""
        a = float(amplitude_m_s2)
        return (float(np.interp(a, self.amplitude_m_s2, self.damping_ratios)),
                float(np.interp(a, self.amplitude_m_s2, self.frequencies_hz)))


@dataclass
class CycleByCycleModalModel:
    """Moving-force model of mode 1 with properties updated at each response peak.

    bridge: a ModalBridge (mode 1 shape and modal mass are used; its ξ, f only until the
    first peak is replaced by the table at zero amplitude). Output: mode-1 response at
    output_points_m. Streaming equals offline: the cycle state is carried between blocks.
    """

    name: str
    bridge: object
    output_points_m: np.ndarray
    fs_hz: float
    dependence: AmplitudeDependence
    _z: np.ndarray = field(default=None, init=False, repr=False)
    _f_last: float = field(default=0.0, init=False, repr=False)
    _acc_hist: list = field(default_factory=list, init=False, repr=False)
    _props: tuple = field(default=None, init=False, repr=False)
    _next: int | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self.fs_hz = require_positive("fs_hz", self.fs_hz)
        self.output_points_m = np.atleast_1d(np.asarray(self.output_points_m, float))
        self._mass = float(self.bridge.modal_masses_kg[0])
        self._out = self.bridge.shape(self.output_points_m)[:, 0]
        grid = np.linspace(0, self.bridge.span_m, 1001)
        self._peak_shape = float(np.max(np.abs(self.bridge.shape(grid)[:, 0])))
        self._cache: dict[tuple[float, float], object] = {}

    def reset(self) -> None:
        self._z, self._f_last, self._acc_hist, self._props, self._next = None, 0.0, [], None, None

    def _matrices(self, xi: float, f_hz: float):
        key = (round(xi, 12), round(f_hz, 12))
        if key not in self._cache:
            w = 2 * np.pi * f_hz
            self._cache[key] = step_matrices(np.array([[1.0]]), np.array([[2 * xi * w]]),
                                             np.array([[w * w]]), 1.0 / self.fs_hz, "exact")
        return self._cache[key]

    def step(self, block: WalkerBlock) -> ResponseBlock:
        force, pos = as_walker_arrays(block, None)
        if self._next is not None and int(block.first_index) != self._next:
            raise BlockError(f"first_index={block.first_index}, expected {self._next}; blocks must be contiguous")
        on = np.isfinite(force) & np.isfinite(pos) & (pos >= 0) & (pos <= self.bridge.span_m)
        g = np.where(on, force, 0.0)
        phi = self.bridge.shape(np.where(on, pos, np.nan).reshape(-1))[:, 0].reshape(pos.shape)
        modal_f = np.sum(phi * g, axis=1) / self._mass      # eq 6.16, per unit modal mass
        n = modal_f.size
        q = np.empty((n, 3))
        k0 = 0
        if self._z is None:
            self._props = self.dependence.at(0.0)
            self._z = np.zeros(2)
            self._f_last = modal_f[0] if n else 0.0
            q[0] = (0.0, 0.0, modal_f[0]) if n else 0
            if n:
                self._acc_hist = [modal_f[0] * self._peak_shape]
            k0 = 1
        for k in range(k0, n):
            xi, f_hz = self._props
            m = self._matrices(xi, f_hz)
            self._z = m.phi @ self._z + m.gamma_a[:, 0] * self._f_last + m.gamma_b[:, 0] * modal_f[k]
            w = 2 * np.pi * f_hz
            acc = modal_f[k] - 2 * xi * w * self._z[1] - w * w * self._z[0]
            q[k] = (self._z[0], self._z[1], acc)
            self._f_last = modal_f[k]
            self._update_at_peak(acc * self._peak_shape)
        self._next = int(block.first_index) + n
        contact = np.where(on, g, 0.0)
        return ResponseBlock(int(block.first_index), self.fs_hz, self.output_points_m.copy(),
                             np.outer(q[:, 0], self._out), np.outer(q[:, 1], self._out),
                             np.outer(q[:, 2], self._out), contact, q[:, :1].copy())

    def _update_at_peak(self, acc_at_antinode: float) -> None:
        # A peak of |a| ends a cycle: the next cycle uses the properties at that amplitude.
        h = self._acc_hist
        h.append(abs(acc_at_antinode))
        if len(h) > 3:
            del h[0]
        if len(h) == 3 and h[1] > h[0] and h[1] >= h[2]:
            self._props = self.dependence.at(h[1])
