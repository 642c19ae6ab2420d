"""Output dataclasses of the processing chain (what the processing node publishes)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .footsteps import Footstep, PacingUpdate
from .force_plate import FullContactCheck


@dataclass(frozen=True)
class WalkerStateBlock:
    """Walker state per sample of one block (hsi_msgs/WalkerState).

    Attributes:
        first_index: sample index of row 0 since the trigger.
        fs_hz: sample rate, Hz.
        x_m, y_m: walker position (along span from support A, lateral + right), m; NaN = blanked.
        on_bridge: walker on the bridge (trigger window, or load cells as fallback).
        valid: x_m/y_m usable (enough force, healthy sensors, tare known).
        velocity_m_s: line-fit walking velocity so far, m/s; NaN until enough on-bridge data.
        pacing_hz: latest pacing-frequency estimate, Hz; NaN until known.
    """

    first_index: int
    fs_hz: float
    x_m: np.ndarray
    y_m: np.ndarray
    on_bridge: np.ndarray
    valid: np.ndarray
    velocity_m_s: float
    pacing_hz: float


@dataclass(frozen=True)
class GrfBlock:
    """Processed forces and mid-span acceleration of one block (hsi_msgs/GrfBlock).

    Attributes:
        bridge_force_n: walker force on the bridge G_BS = G_lc − tare − M_I a_mid, N.
        bridge_force_valid: per sample, False where a load cell / accelerometer is suspect.
        force_plate_fz_n: plate Fz with the moving-mass inertia removed, N.
        force_plate_valid: per sample validity of force_plate_fz_n.
        insole_left_n, insole_right_n: calibrated, swing-zeroed foot forces, N (NaN until calibrated).
        insole_left_valid, insole_right_valid: per sample validity of those.
        acceleration_mid_m_s2: mean of the two mid-span channels, m/s².
        acceleration_filtered_m_s2: the same through the causal Butterworth filter, m/s².
        filter_delay_s: group delay of that filter at the bridge frequency, s.
        inertial_mass_kg: M_I used, kg.
    """

    first_index: int
    fs_hz: float
    bridge_force_n: np.ndarray
    bridge_force_valid: np.ndarray
    force_plate_fz_n: np.ndarray
    force_plate_valid: np.ndarray
    insole_left_n: np.ndarray
    insole_right_n: np.ndarray
    insole_left_valid: np.ndarray
    insole_right_valid: np.ndarray
    acceleration_mid_m_s2: np.ndarray
    acceleration_filtered_m_s2: np.ndarray
    filter_delay_s: float
    inertial_mass_kg: float


@dataclass(frozen=True)
class PlateStep:
    """One contact on the force plate and its full-contact check (thesis 5.4).

    Attributes:
        start, end: first sample in contact and first sample after it.
        check: the three criteria; ``check.full_contact`` accepts the step.
        foot: foot of the matching insole step ("" when none matched).
        insole_heel_strike: heel-strike index of that insole step, or None.
    """

    start: int
    end: int
    check: FullContactCheck
    foot: str = ""
    insole_heel_strike: int | None = None


@dataclass(frozen=True)
class ProcessedBlock:
    """Everything the Processor returns for one synchronous set of device blocks.

    Attributes:
        walker, grf: per-sample outputs.
        footsteps: insole footsteps that ended in this block (heel-strike order).
        pacing: pacing updates those footsteps gave.
        plate_steps: plate contacts whose check completed in this block.
        warnings: one line each, naming the sensor or parameter to check.
    """

    walker: WalkerStateBlock
    grf: GrfBlock
    footsteps: list[Footstep] = field(default_factory=list)
    pacing: list[PacingUpdate] = field(default_factory=list)
    plate_steps: list[PlateStep] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
