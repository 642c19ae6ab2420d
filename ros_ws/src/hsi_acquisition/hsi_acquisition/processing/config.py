"""Configuration of the processing chain (one frozen dataclass, SI units in the names)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .acceleration import MONASH_FILTER, FilterSpec
from .errors import ConfigurationError, require_positive
from .force_plate import PlateGeometry
from .layout import LoadCellLayout, default_layout


@dataclass(frozen=True)
class ProcessingConfig:
    """Parameters of the processing chain for one bridge and trial.

    Attributes:
        layout: load-cell positions (default: the Monash 8.7 m × 1.5 m corners).
        inertial_mass_kg: M_I of mode 1 for G_I = M_I a_mid (610 kg covered Monash), kg.
        fs_hz: DAQ sample rate, Hz.
        bridge_frequency_hz: mode-1 frequency at which the filter delay is reported, Hz.
        acceleration_filter: Butterworth filter of the mid-span acceleration.
        plate: force-plate geometry and moving mass.
        subject_mass_kg: test-subject mass, kg (0 = unknown: insoles stay uncalibrated).
        insole_raw_per_n: given (left, right) calibration factors, raw counts per N;
            None = walk calibration from the trial itself.
        load_cell_tare_n: unloaded reading of each cell, N; None = mean over the first
            ``tare_window_s`` of the trial (the walker stands off the bridge then).
        tare_window_s: length of that tare window, s.
        min_walker_force_n: walker force below which position is blanked, N.
        contact_threshold_n: insole / plate force that counts as foot contact, N.
        insole_calibration_s: walking to buffer before the live walk calibration, s.
        insole_min_strides: whole strides per foot the walk calibration needs.
        saturation_share_limit: share of sensels at 255 above which a warning is raised.
        min_velocity_fit_s: on-bridge time before the live velocity is reported, s.
        plate_match_timeout_s: wait for the matching insole step of a plate step, s.
    """

    layout: LoadCellLayout = field(default_factory=lambda: default_layout(8.7, 1.5))
    inertial_mass_kg: float = 610.0
    fs_hz: float = 500.0
    bridge_frequency_hz: float = 5.6
    acceleration_filter: FilterSpec = MONASH_FILTER
    plate: PlateGeometry = field(default_factory=PlateGeometry)
    subject_mass_kg: float = 0.0
    insole_raw_per_n: tuple[float, float] | None = None
    load_cell_tare_n: tuple[float, ...] | None = None
    tare_window_s: float = 0.5
    min_walker_force_n: float = 100.0
    contact_threshold_n: float = 30.0
    insole_calibration_s: float = 8.0
    insole_min_strides: int = 3
    saturation_share_limit: float = 0.02
    min_velocity_fit_s: float = 1.0
    plate_match_timeout_s: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.layout, LoadCellLayout):
            raise ConfigurationError("ProcessingConfig.layout must be a LoadCellLayout (see layout.default_layout)")
        if not (np.isfinite(self.inertial_mass_kg) and self.inertial_mass_kg >= 0):
            raise ConfigurationError(
                f"ProcessingConfig.inertial_mass_kg must be ≥ 0 kg (610 for covered Monash), got {self.inertial_mass_kg}"
            )
        for name, unit in (
            ("fs_hz", "Hz"), ("bridge_frequency_hz", "Hz"), ("tare_window_s", "s"),
            ("min_walker_force_n", "N"), ("contact_threshold_n", "N"), ("insole_calibration_s", "s"),
            ("min_velocity_fit_s", "s"), ("plate_match_timeout_s", "s"),
        ):
            require_positive(f"ProcessingConfig.{name}", getattr(self, name), unit)
        if not (np.isfinite(self.subject_mass_kg) and self.subject_mass_kg >= 0):
            raise ConfigurationError("ProcessingConfig.subject_mass_kg must be a mass ≥ 0 kg (0 = unknown)")
        if self.insole_raw_per_n is not None:
            if len(self.insole_raw_per_n) != 2 or not all(v > 0 for v in self.insole_raw_per_n):
                raise ConfigurationError(
                    "ProcessingConfig.insole_raw_per_n must be (left, right) raw counts per N, both > 0, or None"
                )
        if self.load_cell_tare_n is not None and len(self.load_cell_tare_n) != self.layout.n_cells:
            raise ConfigurationError(
                f"ProcessingConfig.load_cell_tare_n needs {self.layout.n_cells} values (one per cell in layout order)"
            )
        if int(self.insole_min_strides) != self.insole_min_strides or self.insole_min_strides < 1:
            raise ConfigurationError("ProcessingConfig.insole_min_strides must be a positive integer")
        if not 0 < self.saturation_share_limit <= 1:
            raise ConfigurationError("ProcessingConfig.saturation_share_limit must be a share in (0, 1]")

    @property
    def subject_weight_n(self) -> float:
        return self.subject_mass_kg * 9.80665

    @property
    def tare_samples(self) -> int:
        return max(1, int(round(self.tare_window_s * self.fs_hz)))
