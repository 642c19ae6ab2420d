"""The laboratory footbridges (SPEC §7; thesis 5.2, 6.4.2, Table 7.1)."""
from __future__ import annotations

from dataclasses import dataclass

from .errors import PresetError
from .fe_bridge import FEBridge
from .modal_bridge import ModalBridge


@dataclass(frozen=True)
class BridgePreset:
    """Measured properties of a laboratory footbridge. Lengths m, masses kg, Hz.

    Mode shapes are taken as simply supported with unit amplitude; modal_mass_kg is the
    measured mode-1 modal mass for that scaling (it differs from mL/2 because of the
    covering and force plate, thesis 6.4.2) and is used for every mode.
    """

    name: str
    span_m: float
    width_m: float
    mass_per_length_kg_m: float
    total_mass_kg: float
    frequencies_hz: tuple[float, ...]
    damping_ratios: tuple[float, ...]
    modal_mass_kg: float
    inertial_mass_kg: float | None
    accelerometer_x_m: float
    force_plate_x_m: float | None
    force_plate_y_m: float | None
    force_plate_moving_mass_kg: float | None
    force_plate_mass_kg: float | None
    covering_thickness_m: float
    resonant_pacing_hz: float

    def modal_bridge(self, n_modes: int = 1) -> ModalBridge:
        """Simply-supported modal model; higher modes at j² f_1 unless measured."""
        bridge = ModalBridge.simply_supported(self.span_m, 2 * self.modal_mass_kg / self.span_m,
                                              self.frequencies_hz[0], n_modes=n_modes,
                                              damping_ratio=self.damping_ratios[0])
        freqs = bridge.frequencies_hz.copy()
        xis = bridge.damping_ratios.copy()
        for j in range(min(n_modes, len(self.frequencies_hz))):
            freqs[j] = self.frequencies_hz[j]
            xis[j] = self.damping_ratios[min(j, len(self.damping_ratios) - 1)]
        return ModalBridge(self.span_m, freqs, xis, bridge.modal_masses_kg, bridge.mode_shapes)

    def fe_bridge(self, n_elements: int = 10) -> FEBridge:
        """Uniform FE beam with the mode-1 frequency and modal mass of the preset."""
        return FEBridge.from_frequency(self.span_m, 2 * self.modal_mass_kg / self.span_m,
                                       self.frequencies_hz[0], n_elements=n_elements,
                                       damping_ratio=self.damping_ratios[0])


_PRESETS = {
    "monash": BridgePreset(
        name="monash", span_m=8.7, width_m=1.5, mass_per_length_kg_m=99.8, total_mass_kg=939.0,
        frequencies_hz=(5.57,), damping_ratios=(0.006,), modal_mass_kg=487.0,
        inertial_mass_kg=610.0, accelerometer_x_m=4.35, force_plate_x_m=4.35,
        # Thesis 5.2.2: 200 mm off the centreline towards the left edge (+y = right).
        force_plate_y_m=-0.2, force_plate_moving_mass_kg=21.3, force_plate_mass_kg=38.0,
        covering_thickness_m=0.004, resonant_pacing_hz=1.87),
    "warwick": BridgePreset(
        name="warwick", span_m=16.2, width_m=2.0, mass_per_length_kg_m=829.0, total_mass_kg=16500.0,
        frequencies_hz=(2.43,), damping_ratios=(0.003,), modal_mass_kg=7614.0,
        inertial_mass_kg=None, accelerometer_x_m=8.1, force_plate_x_m=None, force_plate_y_m=None,
        force_plate_moving_mass_kg=None, force_plate_mass_kg=None, covering_thickness_m=0.0,
        resonant_pacing_hz=2.4),
}


def preset_names() -> tuple[str, ...]:
    return tuple(sorted(_PRESETS))


def bridge_preset(name: str) -> BridgePreset:
    """The named laboratory footbridge ("monash" or "warwick")."""
    key = str(name).strip().lower()
    if key not in _PRESETS:
        raise PresetError(f"bridge preset {name!r} is unknown; choose one of {list(preset_names())}")
    return _PRESETS[key]
