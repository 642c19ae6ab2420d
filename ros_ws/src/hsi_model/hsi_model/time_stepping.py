"""One-step maps z_{k+1} = Φ z_k + Γa f_k + Γb f_{k+1} of M d̈ + C ḋ + K d = f(t).

State z = [d; ḋ]. Two integrators give matrices of this same form, so the coupled models
step with either:

* ``"exact"`` — the exact discrete-time solution for a force varying linearly between
  samples (first-order hold), from one matrix exponential of an augmented matrix.
  Exact for linear time-invariant systems; computed once per (system, dt).
* ``"newmark"`` — Newmark-β average acceleration (γ = 1/2, β = 1/4), unconditionally
  stable, second order; written as the same linear map by linearity in (z_k, f_k, f_{k+1}).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .errors import ConfigurationError, require_positive

METHODS = ("exact", "newmark")


@dataclass(frozen=True)
class StepMatrices:
    """Φ (2n, 2n), Γa and Γb (2n, n) of one time step dt_s."""

    phi: np.ndarray
    gamma_a: np.ndarray
    gamma_b: np.ndarray
    dt_s: float


def step_matrices(mass: np.ndarray, damping: np.ndarray, stiffness: np.ndarray,
                  dt_s: float, method: str = "exact") -> StepMatrices:
    """Discretise M d̈ + C ḋ + K d = f over one step dt_s with the chosen method."""
    require_positive("dt_s", dt_s)
    if method == "exact":
        return _first_order_hold(mass, damping, stiffness, dt_s)
    if method == "newmark":
        return _newmark_average_acceleration(mass, damping, stiffness, dt_s)
    raise ConfigurationError(f"method {method!r} is unknown; choose one of {METHODS}")


def state_matrices(mass: np.ndarray, damping: np.ndarray, stiffness: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """A = [[0, I], [−M⁻¹K, −M⁻¹C]], B = [[0], [M⁻¹]] (thesis eq 2.109)."""
    n = mass.shape[0]
    minv = np.linalg.inv(mass)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ stiffness
    a[n:, n:] = -minv @ damping
    b = np.zeros((2 * n, n))
    b[n:] = minv
    return a, b


def _first_order_hold(mass, damping, stiffness, dt_s) -> StepMatrices:
    # expm([[A h, B h, 0], [0, 0, I], [0, 0, 0]]) holds Φ, Γ_zoh and the ramp integral Γ_ramp.
    a, b = state_matrices(mass, damping, stiffness)
    ns, ni = b.shape
    aug = np.zeros((ns + 2 * ni, ns + 2 * ni))
    aug[:ns, :ns] = a * dt_s
    aug[:ns, ns:ns + ni] = b * dt_s
    aug[ns:ns + ni, ns + ni:] = np.eye(ni)
    e = scipy.linalg.expm(aug)
    phi = e[:ns, :ns]
    g_zoh = e[:ns, ns:ns + ni]
    g_ramp = e[:ns, ns + ni:]
    return StepMatrices(phi=phi, gamma_a=g_zoh - g_ramp, gamma_b=g_ramp, dt_s=dt_s)


def _newmark_average_acceleration(mass, damping, stiffness, h) -> StepMatrices:
    beta, gamma = 0.25, 0.5
    n = mass.shape[0]
    minv = np.linalg.inv(mass)
    k_hat_inv = np.linalg.inv(stiffness + gamma / (beta * h) * damping + mass / (beta * h**2))
    # Columns of the inputs (d_k, v_k, f_k, f_{k+1}) applied one at a time: the map is linear.
    eye, zero = np.eye(n), np.zeros((n, n))

    def advance(d, v, f0, f1):
        acc = minv @ (f0 - damping @ v - stiffness @ d)
        rhs = (f1 + mass @ (d / (beta * h**2) + v / (beta * h) + (1 / (2 * beta) - 1) * acc)
               + damping @ (gamma / (beta * h) * d + (gamma / beta - 1) * v
                            + h * (gamma / (2 * beta) - 1) * acc))
        d1 = k_hat_inv @ rhs
        v1 = gamma / (beta * h) * (d1 - d) + (1 - gamma / beta) * v + h * (1 - gamma / (2 * beta)) * acc
        return np.vstack([d1, v1])

    phi = np.hstack([advance(eye, zero, zero, zero), advance(zero, eye, zero, zero)])
    return StepMatrices(phi=phi, gamma_a=advance(zero, zero, eye, zero),
                        gamma_b=advance(zero, zero, zero, eye), dt_s=h)
