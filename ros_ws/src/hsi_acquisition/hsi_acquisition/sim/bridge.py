"""The bridge as the simulator sees it: geometry and dynamics resolved from a preset plus
overrides, and a thin link that steps an ``hsi_model`` structure model block by block.

The physics of the deck (modal equations, MSMD coupling, time stepping) lives entirely in
hsi_model; this module only chooses the model, feeds it the walker and turns its response
into what the instruments need: the modal accelerations q̈_j (recovered exactly from the
accelerations at a few output points, ẅ(x_p) = Σ_j φ_j(x_p) q̈_j) and the support
reactions of the deck's inertial load −m(x)ẅ(x).

Sign convention: hsi_model displacements are positive along the walker's load (down).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import BridgeConfig, InteractionConfig
from .errors import SimConfigError, SimModelError

try:  # the model package is a sibling ROS package; keep the import error readable
    import hsi_model
    from hsi_model import ModalBridge, PedestrianParams, WalkerBlock, make_model
    from hsi_model.modal_bridge import simply_supported_shapes
    from hsi_model.pedestrians import calibrated_damping_ratio, resonant_harmonic
except ImportError as exc:  # pragma: no cover - exercised only without hsi_model
    hsi_model = None
    _IMPORT_ERROR = exc


@dataclass(frozen=True)
class BridgeSetup:
    """Resolved bridge of a trial (SI units).

    Attributes:
        name: preset name or "custom".
        span_m, width_m: support spacing L and load-cell lateral spacing W, m.
        mass_per_length_kg_m: deck mass per metre, kg/m.
        frequencies_hz, damping_ratios, modal_masses_kg: one entry per simulated mode.
        inertial_mass_kg: M_I of mode 1 (eq 5.3–5.4), kg.
        accelerometer_x_m: along-span position of the edge accelerometers, m.
        force_plate_x_m, force_plate_y_m: plate centre, m; None = no plate in the deck.
        force_plate_moving_mass_kg: M_fp, kg (0 when there is no plate).
        covering_thickness_m: covering h above the plate surface, m.
    """

    name: str
    span_m: float
    width_m: float
    mass_per_length_kg_m: float
    frequencies_hz: tuple[float, ...]
    damping_ratios: tuple[float, ...]
    modal_masses_kg: tuple[float, ...]
    inertial_mass_kg: float
    accelerometer_x_m: float
    force_plate_x_m: float | None
    force_plate_y_m: float | None
    force_plate_moving_mass_kg: float
    covering_thickness_m: float

    @property
    def n_modes(self) -> int:
        return len(self.frequencies_hz)

    def modal_bridge(self) -> "ModalBridge":
        """Simply-supported unit mode shapes φ_j = sin(jπx/L) with these modal properties."""
        _require_model()
        return ModalBridge(self.span_m, np.array(self.frequencies_hz), np.array(self.damping_ratios),
                           np.array(self.modal_masses_kg), simply_supported_shapes(self.span_m, self.n_modes))


def resolve_bridge(config: BridgeConfig) -> BridgeSetup:
    """Preset values (hsi_model.presets) overridden by every field given in ``config``."""
    _require_model()
    preset = None
    if config.preset:
        try:
            preset = hsi_model.bridge_preset(config.preset)
        except hsi_model.PresetError as exc:
            raise SimConfigError(f"bridge.preset: {exc}") from None

    def pick(name: str, required: bool = True):
        value = getattr(config, name)
        if value is None and preset is not None:
            value = getattr(preset, name)
        if value is None and required:
            raise SimConfigError(f"bridge.{name} is required for a custom bridge (preset '')")
        return value

    span = float(pick("span_m"))
    mass = float(pick("mass_per_length_kg_m"))
    n = int(config.n_modes)
    f_given = tuple(pick("frequencies_hz"))
    xi_given = tuple(pick("damping_ratios"))
    if not f_given or not xi_given:
        raise SimConfigError("bridge.frequencies_hz and bridge.damping_ratios need at least one value")
    # Unmeasured higher modes of a uniform simply-supported beam sit at j² f_1.
    freqs = tuple(f_given[j] if j < len(f_given) else f_given[0] * (j + 1) ** 2 for j in range(n))
    xis = tuple(xi_given[min(j, len(xi_given) - 1)] for j in range(n))
    uses_preset_mass = preset is not None and config.span_m is None and config.mass_per_length_kg_m is None
    modal_mass = preset.modal_mass_kg if uses_preset_mass else mass * span / 2.0
    inertial = pick("inertial_mass_kg", required=False)
    if inertial is None:
        inertial = 2.0 * mass * span / np.pi  # ∫ m sin(πx/L) dx of a uniform deck
    plate_x = pick("force_plate_x_m", required=False)
    plate_y = pick("force_plate_y_m", required=False)
    plate_mass = pick("force_plate_moving_mass_kg", required=False)
    setup = BridgeSetup(
        name=config.preset or "custom", span_m=span, width_m=float(pick("width_m")),
        mass_per_length_kg_m=mass, frequencies_hz=freqs, damping_ratios=xis,
        modal_masses_kg=tuple([float(modal_mass)] * n), inertial_mass_kg=float(inertial),
        accelerometer_x_m=float(pick("accelerometer_x_m")),
        force_plate_x_m=None if plate_x is None else float(plate_x),
        force_plate_y_m=None if plate_x is None else float(plate_y or 0.0),
        force_plate_moving_mass_kg=float(plate_mass or 0.0),
        covering_thickness_m=float(pick("covering_thickness_m", required=False) or 0.0),
    )
    _check_setup(setup)
    return setup


def _check_setup(s: BridgeSetup) -> None:
    for name in ("span_m", "width_m", "mass_per_length_kg_m", "inertial_mass_kg"):
        if not getattr(s, name) > 0:
            raise SimConfigError(f"bridge.{name} must be > 0, got {getattr(s, name)}")
    if any(f <= 0 for f in s.frequencies_hz) or any(not 0 <= x < 1 for x in s.damping_ratios):
        raise SimConfigError("bridge.frequencies_hz must be > 0 Hz and damping_ratios in [0, 1)")
    if not 0 < s.accelerometer_x_m < s.span_m:
        raise SimConfigError(f"bridge.accelerometer_x_m must lie inside the span (0, {s.span_m}) m")
    if s.force_plate_x_m is not None and not 0 < s.force_plate_x_m < s.span_m:
        raise SimConfigError(f"bridge.force_plate_x_m must lie inside the span (0, {s.span_m}) m")


@dataclass(frozen=True)
class WalkerBody:
    """The interacting body model actually used (thesis 7.5 calibration by default)."""

    kind: str                    # "MSMD" or "MF"
    mass_kg: float
    frequency_hz: float | None
    damping_ratio: float | None


def walker_body(interaction: InteractionConfig, mass_kg: float, bridge_frequency_hz: float) -> WalkerBody:
    """MSMD with m_p = subject mass, f_p = f_b/k (f_b ∈ [1.6k, 2.4k]) and ξ_p = 0.38 ln m_p − 1.42
    (thesis 7.5.1, eq 7.17) unless overridden; MF when HSI is off."""
    _require_model()
    if not interaction.hsi:
        return WalkerBody("MF", mass_kg, None, None)
    f_p = interaction.msmd_frequency_hz
    if f_p is None:
        f_p = bridge_frequency_hz / resonant_harmonic(bridge_frequency_hz)
    xi_p = interaction.msmd_damping_ratio
    if xi_p is None:
        try:
            xi_p = calibrated_damping_ratio(mass_kg)
        except hsi_model.ConfigurationError as exc:
            raise SimConfigError(f"interaction.msmd_damping_ratio: {exc}; set it explicitly") from None
    return WalkerBody("MSMD", mass_kg, float(f_p), float(xi_p))


@dataclass
class DeckResponse:
    """One block of the deck's response as the instruments need it (model sign: + down).

    Attributes:
        contact_force_n: (n,) force the walker actually puts on the deck, N.
        modal_displacement: (n, n_modes) modal coordinates q_j, m.
        modal_acceleration: (n, n_modes) q̈_j, m/s².
        accel_accelerometer_m_s2: (n,) ẅ at the accelerometer section, m/s².
        accel_plate_m_s2: (n,) ẅ at the force plate, m/s² (zeros without a plate).
        inertial_reaction_n: (n, 2) reactions at support A (x = 0) and B (x = L) of the
            inertial load −m(x)ẅ(x), N (compression +).
    """

    contact_force_n: np.ndarray
    modal_displacement: np.ndarray
    modal_acceleration: np.ndarray
    accel_accelerometer_m_s2: np.ndarray
    accel_plate_m_s2: np.ndarray
    inertial_reaction_n: np.ndarray


class DeckLink:
    """Steps the hsi_model model of the deck with the walker's on-deck force, one call per block."""

    def __init__(self, setup: BridgeSetup, body: WalkerBody, fs_hz: float) -> None:
        _require_model()
        self.setup = setup
        self.body = body
        bridge = setup.modal_bridge()
        n = setup.n_modes
        # Enough well-spread points to solve ẅ(x_p) = Φ q̈ for every mode, plus the sensors.
        solve_points = setup.span_m * (np.arange(1, 2 * n + 2) / (2 * n + 2))
        plate_x = setup.force_plate_x_m if setup.force_plate_x_m is not None else setup.accelerometer_x_m
        points = np.concatenate([[setup.accelerometer_x_m, plate_x], solve_points])
        self._phi_solve = np.linalg.pinv(bridge.shape(solve_points))       # (n, n_points)
        self._has_plate = setup.force_plate_x_m is not None
        pedestrians = None
        if body.kind == "MSMD":
            pedestrians = [PedestrianParams(body.mass_kg, body.frequency_hz, body.damping_ratio)]
        try:
            self._model = make_model(body.kind, bridge, points, fs_hz, pedestrians=pedestrians)
        except hsi_model.ConfigurationError as exc:
            raise SimModelError(f"hsi_model refused the deck model: {exc}") from None
        self._fs_hz = float(fs_hz)
        self.inertial_coefficients_kg = inertial_reaction_coefficients(setup, bridge)

    def step(self, first_index: int, force_n: np.ndarray, position_m: np.ndarray) -> DeckResponse:
        """Advance over one block; force_n (n,) on the deck at position_m (n,), NaN = off."""
        block = WalkerBlock(first_index=int(first_index), fs_hz=self._fs_hz,
                            force_n=force_n[:, None], position_m=position_m[:, None])
        response = self._model.step(block)
        acc = response.acceleration_m_s2
        q_acc = acc[:, 2:] @ self._phi_solve.T
        reactions = -q_acc @ self.inertial_coefficients_kg.T
        return DeckResponse(
            contact_force_n=response.contact_force_n[:, 0],
            modal_displacement=response.modal_displacement,
            modal_acceleration=q_acc,
            accel_accelerometer_m_s2=acc[:, 0],
            accel_plate_m_s2=acc[:, 1] if self._has_plate else np.zeros(acc.shape[0]),
            inertial_reaction_n=reactions,
        )


def inertial_reaction_coefficients(setup: BridgeSetup, bridge: "ModalBridge") -> np.ndarray:
    """(2, n_modes) masses c such that the support reactions of the inertial load are
    R_A = −Σ_j c[0, j] q̈_j and R_B = −Σ_j c[1, j] q̈_j.

    By the lever rule of a simply-supported span, c[0, j] = ∫ m φ_j (1 − x/L) dx and
    c[1, j] = ∫ m φ_j x/L dx. Mode 1 is scaled so that c[0, 0] + c[1, 0] equals the
    inertial mass M_I of the bridge (eq 5.3), which for the real decks includes the
    covering and the overhangs beyond the supports.
    """
    x = np.linspace(0.0, setup.span_m, 2001)
    phi = bridge.shape(x)                                                  # (n_x, n_modes)
    lever = np.stack([1.0 - x / setup.span_m, x / setup.span_m])          # (2, n_x)
    coeff = np.trapezoid(setup.mass_per_length_kg_m * lever[:, :, None] * phi[None], x, axis=1)
    coeff[:, 0] *= setup.inertial_mass_kg / coeff[:, 0].sum()
    return coeff


def _require_model() -> None:
    if hsi_model is None:
        raise SimModelError(f"hsi_model is not importable ({_IMPORT_ERROR}); build or source the workspace")
