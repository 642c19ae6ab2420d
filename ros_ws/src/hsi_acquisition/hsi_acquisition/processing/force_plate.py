"""Force plate in the deck: vibration removal and the full-contact footstep check.

Thesis 5.3.3 (eq 5.7): the plate's moving mass M_fp rides on the vibrating deck, so its
reading carries M_fp a_b; G_fp = G_fp_raw − M_fp a_b. Thesis 5.4 (eq 5.8–5.10): a step is a
full-contact step only if its GRF has two peaks and a trough, its duration is within 10 %
of the matching insole step, and its centre of pressure stays on the plate.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError, SignalError, require_positive
from .step_shape import StepShape, step_shape

PLATE_CHANNELS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


@dataclass(frozen=True)
class PlateGeometry:
    """Force-plate top surface in plate coordinates (origin at the plate centre).

    Attributes:
        length_x_m: plate length along the span, m (Bertec FP4060: 0.6).
        width_y_m: plate width across the span, m (0.4).
        covering_thickness_m: thickness h of the deck covering over the plate, m.
        moving_mass_kg: mass riding on the plate's transducers, kg (21.3 Monash).
    """

    length_x_m: float = 0.6
    width_y_m: float = 0.4
    covering_thickness_m: float = 0.0
    moving_mass_kg: float = 21.3

    def __post_init__(self) -> None:
        require_positive("PlateGeometry.length_x_m", self.length_x_m, "m")
        require_positive("PlateGeometry.width_y_m", self.width_y_m, "m")
        if not (self.covering_thickness_m >= 0.0 and np.isfinite(self.covering_thickness_m)):
            raise ConfigurationError("PlateGeometry.covering_thickness_m must be a finite number ≥ 0 m")
        if not (self.moving_mass_kg >= 0.0 and np.isfinite(self.moving_mass_kg)):
            raise ConfigurationError("PlateGeometry.moving_mass_kg must be a finite number ≥ 0 kg")


def correct_plate_force(fz_raw_n: np.ndarray, a_b_m_s2: np.ndarray, moving_mass_kg: float) -> np.ndarray:
    """Vertical plate force without the deck-vibration inertia, G_fp = G_raw − M_fp a_b, N (eq 5.7)."""
    fz = np.asarray(fz_raw_n, dtype=float)
    a = np.asarray(a_b_m_s2, dtype=float)
    if fz.shape != a.shape:
        raise SignalError(f"correct_plate_force: fz_raw_n {fz.shape} and a_b_m_s2 {a.shape} must match")
    return fz - float(moving_mass_kg) * a


def centre_of_pressure(plate: np.ndarray, covering_thickness_m: float, min_fz_n: float = 20.0) -> np.ndarray:
    """Centre of pressure (x_cp, y_cp) in plate coordinates, m (thesis eq 5.10).

    x_cp = (−h Gx − My)/Gz, y_cp = (−h Gy + Mx)/Gz; NaN where Gz < ``min_fz_n``.

    Args:
        plate: (n, 6) columns Fx Fy Fz Mx My Mz (N, N·m), Fz inertia-corrected or not.
        covering_thickness_m: h, height of the contact surface above the plate top, m.
    """
    p = np.asarray(plate, dtype=float)
    if p.ndim != 2 or p.shape[1] != 6:
        raise SignalError(f"centre_of_pressure: plate must be (n, 6) Fx Fy Fz Mx My Mz, got {p.shape}")
    fx, fy, fz, mx, my = (p[:, i] for i in range(5))
    h = float(covering_thickness_m)
    ok = np.isfinite(fz) & (fz >= min_fz_n)
    safe = np.where(ok, fz, 1.0)
    x = np.where(ok, (-h * fx - my) / safe, np.nan)
    y = np.where(ok, (-h * fy + mx) / safe, np.nan)
    return np.column_stack([x, y])


@dataclass(frozen=True)
class FullContactCheck:
    """Outcome of the three full-contact criteria of thesis 5.4 for one plate step.

    Attributes:
        two_peaks: Gmax1 > Gmin < Gmax2 with a clear trough between two peaks (eq 5.8).
        duration_ok: |t_fp − t_ts|/t_ts ≤ tolerance against the matching insole step (eq 5.9);
            False when no insole step was available.
        cop_inside: centre of pressure stayed on the plate during the step.
        duration_error: (t_fp − t_ts)/t_ts, NaN without an insole step.
        shape: the step's peaks and trough.
    """

    two_peaks: bool
    duration_ok: bool
    cop_inside: bool
    duration_error: float
    shape: StepShape

    @property
    def full_contact(self) -> bool:
        return self.two_peaks and self.duration_ok and self.cop_inside


def cop_inside_plate(cop_m: np.ndarray, geometry: PlateGeometry, margin_m: float = 0.0) -> bool:
    """True when every finite CoP sample lies on the plate (shrunk by ``margin_m``)."""
    c = np.asarray(cop_m, dtype=float)
    c = c[np.all(np.isfinite(c), axis=1)]
    if c.size == 0:
        return False
    hx = geometry.length_x_m / 2.0 - margin_m
    hy = geometry.width_y_m / 2.0 - margin_m
    return bool(np.all(np.abs(c[:, 0]) <= hx) and np.all(np.abs(c[:, 1]) <= hy))


def check_full_contact(
    fz_n: np.ndarray,
    cop_m: np.ndarray,
    fs_hz: float,
    insole_duration_s: float | None,
    geometry: PlateGeometry,
    duration_tolerance: float = 0.10,
    min_prominence_fraction: float = 0.05,
) -> FullContactCheck:
    """Full-contact test of one plate step (thesis eq 5.8–5.10).

    Args:
        fz_n: corrected plate Fz over the contact only (heel strike to toe off), N.
        cop_m: (n, 2) centre of pressure over the same samples, m.
        fs_hz: sample rate, Hz.
        insole_duration_s: duration of the matching insole step, s; None if unmatched.
        geometry: plate size.
        duration_tolerance: allowed relative duration difference (0.1 in the thesis).
        min_prominence_fraction: peaks must stand this fraction of the step maximum above
            the trough, so sensor noise on a one-peaked partial step is not a trough.
    """
    fs = require_positive("fs_hz", fs_hz, "Hz")
    fz = np.asarray(fz_n, dtype=float)
    if fz.ndim != 1 or fz.size < 3:
        raise SignalError(f"check_full_contact: fz_n must be 1-D with ≥ 3 samples, got shape {fz.shape}")
    shape = step_shape(fz, min_prominence_fraction)
    t_fp = fz.size / fs
    if insole_duration_s is not None and insole_duration_s > 0:
        err = (t_fp - insole_duration_s) / insole_duration_s
        duration_ok = abs(err) <= duration_tolerance
    else:
        err, duration_ok = float("nan"), False
    return FullContactCheck(
        two_peaks=shape.two_peaks,
        duration_ok=bool(duration_ok),
        cop_inside=cop_inside_plate(cop_m, geometry),
        duration_error=float(err),
        shape=shape,
    )
