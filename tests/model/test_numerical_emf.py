"""Numerical EMF (thesis 3.4.3): RM-plot matching by bisection, against closed forms."""
import numpy as np
import pytest

from helpers import MASS_KG_M, SPAN_M, WALKER, modal_example
from hsi_model import analytical_equivalent_damping
from hsi_model.numerical_emf import (bisect_equivalent_damping, crossing_rms,
                                     numerical_equivalent_moving_force, rm_error)

FB, XI_B, MU = 2.0, 0.005, 0.01


def smd_amplitude(beta, alpha, xi_p=0.3, mu=MU, xi_b=XI_B):
    """Steady acceleration amplitude (per unit F/M) of a mode with a stationary SMD at the
    antinode: |q̈| = r²/|D| with D = 1 − r² + 2iξ r − μ r² H (SPEC §5, thesis 3.3)."""
    r, rho = beta, beta / alpha
    h = (1 + 2j * xi_p * rho) / (1 - rho**2 + 2j * xi_p * rho)
    return r**2 / abs(1 - r**2 + 2j * xi_b * r - mu * r**2 * h)


def mf_amplitude(beta, f1_hz, xi):
    """Same metric of the bare mode at f1 with damping ξ, forced at f_w = β f_b."""
    r = beta * FB / f1_hz
    return (beta**2) / abs(1 - r**2 + 2j * xi * r)   # (ω_w²/ω_b²)·F/M scaling shared with smd


def test_rm_error_is_eq_3_30():
    assert rm_error(np.array([1.0, 2.0, 3.0]), np.array([1.0, 1.0, 1.0])) == pytest.approx(np.sqrt(5 / 3))


def test_single_beta_without_shift_recovers_the_analytical_xi_eq():
    # At one β and f_eq = f_b the RM match is |D| = |1 − r² + 2iξ r|: exactly the analytical ξ_eq.
    for alpha, beta in [(1.0, 1.0), (1.1, 1.0), (0.9, 0.98)]:
        res = numerical_equivalent_moving_force([beta], lambda b: smd_amplitude(b, alpha),
                                                mf_amplitude, FB, XI_B, 0.05, shift_frequency=False,
                                                rel_tol=1e-12, xi_tol=1e-12)
        exact = analytical_equivalent_damping(XI_B, MU, beta, 0.3, alpha)
        print(f"α={alpha} β={beta}: numerical {res.damping_ratio:.6f}, analytical {exact:.6f}")
        assert res.damping_ratio == pytest.approx(exact, rel=1e-6)


def test_xi_eq_vs_alpha_peaks_at_tuning_and_is_bracketed():
    betas = np.r_[np.arange(0.90, 0.95, 0.01), np.arange(0.95, 1.05, 0.001), np.arange(1.05, 1.101, 0.01)]
    alphas = [0.5, 0.8, 1.0, 1.25, 2.0, 100.0]
    xi = []
    for alpha in alphas:
        res = numerical_equivalent_moving_force(betas, lambda b: smd_amplitude(b, alpha), mf_amplitude,
                                                FB, XI_B, 3 * XI_B)
        assert XI_B <= res.damping_ratio <= 3 * XI_B
        # The optimum improves on the bare bridge damping at the same f_eq (unless nothing to gain).
        bare = rm_error(np.array([mf_amplitude(b, res.frequency_hz, XI_B) for b in betas]), res.reference_rm)
        assert res.error <= bare + 1e-12
        xi.append(res.damping_ratio)
    print(dict(zip(alphas, np.round(xi, 5))))
    k = alphas.index(1.0)
    # A tuned walker (α ≈ 1) is the strongest damper; far from tuning, and for a stiff body
    # (α → ∞, a rigid added mass: only a frequency shift), little damping is added.
    assert max(xi) == xi[k] or max(xi) in (xi[k - 1], xi[k + 1])
    assert xi[0] < xi[k] and xi[-1] < xi[k]
    assert xi[-1] == pytest.approx(XI_B, abs=0.1 * XI_B)


def test_bisection_follows_the_peak_rule():
    # Synthetic RM plot of a unit-mass SDOF: peak ∝ 1/(2ξ); the reference made at ξ = 0.0123.
    betas = np.linspace(0.9, 1.1, 81)
    ref = np.array([mf_amplitude(b, FB, 0.0123) for b in betas])
    res = bisect_equivalent_damping(ref, lambda x: np.array([mf_amplitude(b, FB, x) for b in betas]),
                                    0.005, 0.015, rel_tol=1e-9, xi_tol=1e-9)
    assert res.damping_ratio == pytest.approx(0.0123, rel=1e-6)
    assert res.iterations > 5


def test_crossing_thesis_example_emf_beats_mf():
    # Thesis 3.4.4 set-up (one mode of the 2.5 example): MSMD crossings give R_ref; the EMF
    # (shifted f_eq, bisected ξ) must fit them better than the MF with the bare damping.
    # (The thesis finds 0.84 % with 10 modes; this 1-mode, 40 Hz version lands close.)
    fs, bridge = 40.0, modal_example(1)
    betas = np.round(np.arange(0.95, 1.0501, 0.01), 3)
    ref = lambda b: crossing_rms(bridge, "MSMD", b * FB, 1.25, fs, WALKER)

    def mf(b, f1, xi):
        br = bridge.with_damping(xi)
        br.frequencies_hz = np.array([f1])
        return crossing_rms(br, "MF", b * FB, 1.25, fs, WALKER)

    res = numerical_equivalent_moving_force(betas, ref, mf, FB, XI_B, 3 * XI_B)
    plain = rm_error(np.array([mf(b, FB, XI_B) for b in betas]), res.reference_rm)
    print(f"ξ_eq,num = {res.damping_ratio:.5f} at f_eq = {res.frequency_hz:.3f} Hz "
          f"(β_max {res.beta_max}); E = {res.error:.4f} vs plain MF {plain:.4f}")
    assert XI_B < res.damping_ratio < 3 * XI_B
    assert res.error < 0.5 * plain
