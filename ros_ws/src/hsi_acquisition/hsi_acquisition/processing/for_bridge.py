"""A ProcessingConfig for a bridge preset and subject: what the processing node and the
offline analysis both start from, so live and offline treat a trial the same way."""
from __future__ import annotations

import dataclasses
import math

from hsi_model.presets import bridge_preset

from .acceleration import MONASH_FILTER, WARWICK_FILTER
from .config import ProcessingConfig
from .force_plate import PlateGeometry
from .layout import default_layout


def inertial_mass_of(preset) -> float:
    """M_I of mode 1: the preset's value, else ∫ m φ1 dx = 2mL/π for a uniform simply-supported
    span with φ1(L/2) = 1 (SPEC §4)."""
    if preset.inertial_mass_kg:
        return float(preset.inertial_mass_kg)
    return 2.0 * preset.mass_per_length_kg_m * preset.span_m / math.pi


def processing_config(preset_name: str, subject_mass_kg: float = 0.0, fs_hz: float = 500.0,
                      **overrides) -> ProcessingConfig:
    """Processing parameters of a preset bridge ("monash", "warwick"); overrides win."""
    p = bridge_preset(preset_name)
    plate = PlateGeometry(covering_thickness_m=p.covering_thickness_m or 0.0,
                          moving_mass_kg=p.force_plate_moving_mass_kg or 0.0)
    base = dict(
        layout=default_layout(p.span_m, p.width_m),
        inertial_mass_kg=inertial_mass_of(p),
        fs_hz=fs_hz,
        bridge_frequency_hz=p.frequencies_hz[0],
        acceleration_filter=MONASH_FILTER if p.name == "monash" else WARWICK_FILTER,
        plate=plate,
        subject_mass_kg=max(float(subject_mass_kg), 0.0),
    )
    base.update(overrides)
    return ProcessingConfig(**base)


def with_subject(config: ProcessingConfig, subject_mass_kg: float) -> ProcessingConfig:
    return dataclasses.replace(config, subject_mass_kg=max(float(subject_mass_kg), 0.0))
