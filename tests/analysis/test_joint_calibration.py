"""Joint MSMD calibration (β and ξ_p = a ln m + b together) and the force-band quantity.

Closed forms first: synthetic calibration surfaces whose zero-error set is known exactly,
then the MSMD interaction force against hsi_model's MSMD walker; the simulated-campaign
recovery is in test_calibration_campaign.py.
"""
from __future__ import annotations

import numpy as np
import pytest

from hsi_model import PedestrianParams, WalkerBlock, bridge_preset, make_model, modal_bridge_of

from hsi_analysis.force_calibration import interaction_force
from hsi_analysis.joint_calibration import (CalibrationSurface, CalibrationUndetermined,
                                            calibrate_jointly)

BETAS = np.linspace(0.5, 1.5, 11)
XIS = np.linspace(0.0, 0.6, 13)
MASSES = np.array([50.0, 60.0, 72.0, 85.0, 100.0, 120.0])


def law(m, a=0.38, b=-1.42):
    return a * np.log(m) + b


def surface(masses, sensitivity, beta_true=1.0, sign=1.0, trials_per_subject=2):
    """R_j(β, ξ) = R_M exp(sign·s_i (β − β*) + 2 (ξ − ξ*_i)): E_i = 0 exactly on the line
    ξ = ξ*_i − sign·s_i (β − β*)/2 of each subject (a diagonal valley as in Fig 7.10)."""
    bb, xx = np.meshgrid(BETAS, XIS, indexing="ij")
    responses, measured, subjects, trial_masses = [], [], [], []
    for m in masses:
        s = sensitivity(m)
        for _ in range(trials_per_subject):
            r_m = 2.0
            responses.append(r_m * np.exp(sign * s * (bb - beta_true) + 2.0 * (xx - law(m))))
            measured.append(r_m)
            subjects.append(f"m{m:03.0f}")
            trial_masses.append(m)
    return CalibrationSurface(BETAS, XIS, np.array(responses), np.array(measured), subjects,
                              np.array(trial_masses))


def curved(m):
    # the valley's tilt varies non-linearly with ln m: only β* lets one log law fit all
    return 0.1 + 0.8 * np.log(m / 45.0) ** 2


def test_joint_fit_recovers_a_known_truth_exactly():
    fit = calibrate_jointly(surface(MASSES, curved), n_bootstrap=20)
    print(f"synthetic: beta {fit.beta:.4f}, law {fit.log_slope:.4f} ln m {fit.log_intercept:+.4f}")
    assert fit.beta == pytest.approx(1.0, abs=2e-3)
    m = np.linspace(MASSES.min(), MASSES.max(), 20)
    np.testing.assert_allclose(fit.damping_for(m), law(m), atol=2e-3)
    np.testing.assert_allclose(fit.subject_optimal_damping, law(MASSES), atol=5e-3)
    assert fit.determined and not fit.reasons
    assert fit.beta_interval.low <= fit.beta <= fit.beta_interval.high


def test_subject_errors_through_the_shared_bases_equal_each_subjects_spline():
    """E_i evaluated through the shared B-spline bases (one Bβ(β)ᵀ C_i per β for all
    subjects) equals (R_M − RectBivariateSpline.ev)/R_M of each subject, inside the grid,
    at its edges and held-and-penalised beyond; the zero-damping scan likewise."""
    from scipy.interpolate import RectBivariateSpline

    from hsi_analysis.joint_calibration import _SubjectErrors
    cal = surface(MASSES, curved)
    model = _SubjectErrors(cal)
    r_m, r_msmd = cal.subject_surfaces()
    rng = np.random.default_rng(5)
    for beta in (0.5, 0.73, 1.0, 1.5):
        subjects = rng.integers(0, MASSES.size, 9)
        xis = np.concatenate([rng.uniform(0.0, 0.6, 6), [0.0, 0.6, 0.75]])
        clipped = np.clip(xis, 0.0, 0.6)
        ref = np.array([(r_m[i] - RectBivariateSpline(BETAS, XIS, r_msmd[i], kx=3, ky=3)
                         .ev(beta, x)) / r_m[i] for i, x in zip(subjects, clipped)])
        np.testing.assert_allclose(model.errors(beta, xis, subjects),
                                   ref + 10.0 * (xis - clipped), rtol=1e-11, atol=1e-13)
        xs = np.linspace(0.0, 0.6, 241)
        i = int(subjects[0])
        e = (r_m[i] - RectBivariateSpline(BETAS, XIS, r_msmd[i], kx=3, ky=3)
             .ev(np.full_like(xs, beta), xs)) / r_m[i]
        np.testing.assert_allclose((r_m[i] - model._scan_basis @ model.responses_at(beta)[i])
                                   / r_m[i], e, rtol=1e-11, atol=1e-13)


def test_two_quantities_whose_valleys_cross_pin_beta_where_each_alone_cannot():
    """Each quantity's valley tilts linearly in ln m, so on its own a log law fits at any β
    (β undetermined); the two valleys tilt opposite ways and cross only at β*."""
    linear_a = surface(MASSES, lambda m: 0.2 + 0.5 * np.log(m / 45.0))
    linear_b = surface(MASSES, lambda m: 0.3 + 0.2 * np.log(m / 45.0), sign=-1.0)
    alone = calibrate_jointly(linear_a, n_bootstrap=20)
    both = calibrate_jointly([linear_a, linear_b], n_bootstrap=20, noise_scales=[1.0, 1.0])
    print(f"one quantity: beta {alone.beta:.3f} {alone.beta_interval}; both: {both.beta:.4f}")
    assert both.beta == pytest.approx(1.0, abs=2e-3)
    m = np.linspace(MASSES.min(), MASSES.max(), 20)
    np.testing.assert_allclose(both.damping_for(m), law(m), atol=2e-3)
    # alone, the objective is flat along β: zero at every β whose law stays in the grid
    assert alone.objective < 1e-8


def test_too_few_subjects_or_too_narrow_masses_say_so():
    with pytest.raises(CalibrationUndetermined, match="at least 4 subjects"):
        calibrate_jointly(surface(MASSES[:3], curved), n_bootstrap=5)
    with pytest.raises(CalibrationUndetermined, match="span too little"):
        calibrate_jointly(surface(np.array([70.0, 74.0, 78.0, 82.0]), curved), n_bootstrap=5)


def test_an_optimum_on_the_edge_of_the_range_is_reported_not_returned_silently():
    fit = calibrate_jointly(surface(MASSES, curved, beta_true=1.8), n_bootstrap=10)
    assert not fit.determined
    assert any("edge" in r for r in fit.reasons)
    assert "NOT determined" in fit.message()


def test_interaction_force_equals_hsi_models_msmd_body_force():
    """A standing MSMD walker at mid-span (hsi_model, exact stepping): the deck feels G − σ;
    σ from the deck acceleration alone (FFT transmissibility) must equal G − contact."""
    preset = bridge_preset("monash")
    bridge = modal_bridge_of(preset, 1)
    fs, n = 500.0, 6000
    t = np.arange(n) / fs
    g = 800.0 * (1 + 0.4 * np.sin(2 * np.pi * 1.86 * t) + 0.06 * np.sin(2 * np.pi * 5.58 * t))
    g[:250] *= np.linspace(0, 1, 250)  # a gentle start: the body begins at rest
    x = np.full(n, preset.span_m / 2)
    body = PedestrianParams(80.0, 1.86, 0.25)
    model = make_model("MSMD", bridge, [preset.span_m / 2], fs, pedestrians=[body])
    out = model.step(WalkerBlock(0, fs, g[:, None], x[:, None]))
    sigma_model = g - out.contact_force_n[:, 0]
    sigma = interaction_force(out.acceleration_m_s2[:, 0], fs, body.mass_kg,
                              body.frequency_hz, body.damping_ratio)
    err = np.sqrt(np.mean((sigma - sigma_model)[500:] ** 2)) / np.sqrt(np.mean(sigma_model[500:] ** 2))
    print(f"interaction force rel. RMS difference {err:.2e}")
    assert err < 5e-3
