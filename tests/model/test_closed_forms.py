"""Closed forms: SDOF steady state (thesis eq 6.4), static deflection PL³/48EI, log decrement."""
import numpy as np
import pytest

from hsi_model import FEBridge, ModalBridge, WalkerBlock, make_model

FS = 200.0


def single_mode(xi=0.01):
    return ModalBridge.simply_supported(10.0, 100.0, 5.0, n_modes=1, damping_ratio=xi)


@pytest.mark.parametrize("method", ["exact", "newmark"])
@pytest.mark.parametrize("beta", [0.9, 1.0, 1.1])
def test_steady_state_amplitude_matches_eq_6_4(method, beta):
    # a = (G0/M) β² / sqrt((1−β²)² + (2ξβ)²) for a harmonic force at the antinode (eq 6.4).
    # "exact" is exact for the linearly interpolated force; the 2e-3 left is that
    # interpolation's loss on a sinusoid, 1 − sinc²(ωh/2) ≈ (ωh)²/12 at 40 samples a cycle.
    # Newmark's period elongation (≈ (ωh)²/12) needs a finer step near resonance.
    fs = FS if method == "exact" else 1000.0
    bridge, g0 = single_mode(xi=0.02), 100.0
    w = 2 * np.pi * 5.0 * beta
    t = np.arange(0, 30.0, 1 / fs)
    g = g0 * np.sin(w * t)
    r = make_model("MF", bridge, [5.0], fs, method=method).step(
        WalkerBlock(0, fs, g[:, None], np.full((t.size, 1), 5.0)))
    late = t > 20.0
    basis = np.column_stack([np.sin(w * t[late]), np.cos(w * t[late])])
    coef, *_ = np.linalg.lstsq(basis, r.acceleration_m_s2[late, 0], rcond=None)
    amp = float(np.hypot(*coef))
    m = bridge.modal_masses_kg[0]
    closed = g0 / m * beta**2 / np.sqrt((1 - beta**2) ** 2 + (2 * 0.02 * beta) ** 2)
    err = abs(amp - closed) / closed
    print(f"{method} beta={beta}: a_ss={amp:.5f} closed={closed:.5f} rel.err={err:.2e}")
    assert err < 5e-3


def test_fe_static_midspan_deflection_is_pl3_over_48ei():
    fe = FEBridge(span_m=20.0, flexural_rigidity_n_m2=2e9, mass_per_length_kg_m=500.0, n_elements=8)
    p = 1000.0
    d = np.linalg.solve(fe.stiffness_matrix(), fe.shape([10.0])[0] * p)
    w = fe.shape([10.0])[0] @ d
    closed = p * 20.0**3 / (48 * 2e9)
    print(f"FE w(L/2)={w:.6e} closed={closed:.6e}")
    assert w == pytest.approx(closed, rel=1e-10)   # cubic elements are exact for point loads at nodes


def test_modal_static_deflection_converges_to_pl3_over_48ei():
    # Modal sum Σ φ_j(L/2)² P / (M_j ω_j²) → PL³/48EI with error falling like 1/N³.
    span, m, ei, p = 20.0, 500.0, 2e9, 1000.0
    f1 = np.pi / (2 * span**2) * np.sqrt(ei / m)
    closed = p * span**3 / (48 * ei)
    errors = []
    for n in (1, 3, 9, 27):
        b = ModalBridge.simply_supported(span, m, f1, n_modes=n)
        phi = b.shape([span / 2])[0]
        w = np.sum(phi**2 * p / np.diag(b.stiffness_matrix()))
        errors.append(abs(w - closed) / closed)
    print("modal static error vs N=1,3,9,27:", ["%.2e" % e for e in errors])
    assert errors[0] < 0.015 and all(b < a for a, b in zip(errors, errors[1:])) and errors[-1] < 1e-4


@pytest.mark.parametrize("bridge", ["modal", "fe"])
def test_free_decay_log_decrement_gives_damping(bridge):
    br = single_mode(xi=0.01) if bridge == "modal" else FEBridge.from_frequency(
        10.0, 100.0, 5.0, n_elements=6, damping_ratio=0.01, rayleigh_modes=(1, 2))
    t = np.arange(0, 6.0, 1 / 1000.0)
    g = np.where(t < 0.02, 1000.0, 0.0)          # short pulse, then free vibration
    r = make_model("MF", br, [5.0], 1000.0).step(WalkerBlock(0, 1000.0, g[:, None], np.full((t.size, 1), 5.0)))
    d = r.displacement_m[:, 0]
    peaks = [i for i in range(1, d.size - 1) if d[i] > d[i - 1] and d[i] >= d[i + 1] and t[i] > 0.5]
    n = len(peaks) - 1
    delta = np.log(d[peaks[0]] / d[peaks[-1]]) / n
    xi = delta / np.sqrt(4 * np.pi**2 + delta**2)
    print(f"{bridge}: xi from log decrement = {xi:.5f} (set 0.01)")
    assert xi == pytest.approx(0.01, rel=0.01)
