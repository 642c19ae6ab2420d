"""Sign conventions of docs/CONTRACTS.md: ModelBank predictions are positive UP."""
import numpy as np
import pytest

from hsi_model import bridge_preset
from hsi_model.model_bank import ModelBank, ModelBankConfig, ModelSpec


def test_monash_force_plate_is_left_of_centreline():
    # Thesis 5.2.2: 200 mm towards the left edge; +y is right of the walking direction.
    assert bridge_preset("monash").force_plate_y_m == pytest.approx(-0.2)


def test_static_weight_deflects_the_deck_downwards_negative_up():
    # A constant weight W at mid-span of the one-mode Monash model settles at the static
    # deflection w = W φ(x)² / (M ω²) DOWN (φ(L/2) = 1), i.e. −W/(M ω²) positive up.
    fs, weight = 200.0, 700.0
    p = bridge_preset("monash")
    bank = ModelBank(ModelBankConfig(p, 76.0, n_modes=1, models=(ModelSpec("MF", "MF", "measured"),)))
    n = int(120 * fs)
    out = bank.step_predictions(0, fs, np.full(n, weight), np.full(n, p.span_m / 2), np.nan)["MF"]
    static = -weight / (p.modal_mass_kg * (2 * np.pi * p.frequencies_hz[0]) ** 2)
    print(f"settled displacement {out.displacement_m[-1]:.6e} m, closed form {static:.6e} m")
    assert out.displacement_m[-1] == pytest.approx(static, rel=1e-4)
    # Just after the weight lands the deck accelerates downwards: a_up(0+) < 0, with
    # a(0+) = −W/M for a force applied as a ramp over the first step (first-order hold).
    assert out.acceleration_m_s2[1] < 0
    assert np.mean(out.acceleration_m_s2[1:3]) == pytest.approx(-weight / p.modal_mass_kg, rel=0.05)


def test_harmonic_steady_state_phase_matches_accelerometer_sign():
    # Steady state of F0 cos ωt at resonance on one mode: displacement (down) lags the force by
    # 90°, w_down = F0/(2ξ M ω²) sin ωt, so the accelerometer (−ẅ_down, up) reads
    # a_up = +F0/(2ξ M) sin ωt.
    fs = 500.0
    p = bridge_preset("monash")
    f = p.frequencies_hz[0]
    xi, m = p.damping_ratios[0], p.modal_mass_kg
    t = np.arange(0, 150.0, 1 / fs)
    force = 50.0 * np.cos(2 * np.pi * f * t)
    bank = ModelBank(ModelBankConfig(p, 76.0, n_modes=1, models=(ModelSpec("MF", "MF", "measured"),)))
    a = bank.step(0, fs, force, np.full(t.size, p.span_m / 2), np.nan)["MF"]
    late = t > 120
    expected = 50.0 / (2 * xi * m) * np.sin(2 * np.pi * f * t[late])
    err = np.max(np.abs(a[late] - expected)) / np.max(np.abs(expected))
    print(f"max relative error vs closed form: {err:.2e}")
    assert err < 1e-2
