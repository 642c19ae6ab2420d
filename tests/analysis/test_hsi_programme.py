"""Δ metrics of the experimental-numerical programme on trials with known (absent) HSI."""
import json

import numpy as np
import pytest

from hsi_analysis.errors import AnalysisInputError, TrialRecordError
from hsi_analysis.hsi_programme import ProgrammeOptions, analyze_trial, hsi_deltas
from hsi_analysis.metrics import ComfortClass


def test_deltas_closed_form():
    s2hi, h2si, hsi, ratio = hsi_deltas(1.0, 1.5, 1.2)
    assert (s2hi, h2si, hsi, ratio) == pytest.approx((0.3, 0.2, 0.5, 1 / 1.5))
    with pytest.raises(AnalysisInputError, match="r_m"):
        hsi_deltas(0.0, 1.0, 1.0)


def test_no_hsi_gives_zero_deltas(trial_factory):
    """Same force on both surfaces, R_M from the same MF physics: every Δ ≈ 0."""
    record = trial_factory()
    result = analyze_trial(record, ProgrammeOptions(interacting_models=False))
    print(f"R_M={result.r_m:.4f} R_BS={result.r_bs:.4f} R_RS={result.r_rs:.4f} m/s²; "
          f"Δ_S2HI={result.delta_s2hi:.2e} Δ_H2SI={result.delta_h2si:.2e}; "
          f"f_b={result.bridge_frequency_hz:.4f} Hz ξ_b={result.bridge_damping_ratio:.5f}")
    assert abs(result.delta_s2hi) < 1e-6
    assert abs(result.delta_h2si) < 0.01
    assert abs(result.delta_hsi) < 0.01
    assert result.rm_over_rrs == pytest.approx(1.0, abs=0.01)
    assert result.walking_speed_m_s == pytest.approx(1.2, rel=1e-9)
    assert result.bridge_damping_ratio == pytest.approx(0.006, rel=0.01)
    assert np.abs(result.delta_dlf_percent[:4]).max() < 1.0  # harmonic 5 is absent (zero DLF)
    assert result.comfort_class in tuple(ComfortClass)
    json.dumps(result.to_dict())  # plain JSON types only


def test_reduced_resonant_harmonic_gives_positive_s2hi(trial_factory):
    """BS third harmonic (the resonant one on the 5.57 Hz bridge at 1.87 Hz) at 70 % of RS.
    With the 5–6 Hz filter the response is the third harmonic's alone and linear in it, so
    R_RS/R_BS = 1/0.7 and, with R_M = R_BS, Δ_S2HI = 1/0.7 − 1 = 0.4286, Δ_H2SI = 0."""
    rs = (0.4, 0.1, 0.06, 0.05)
    bs = (0.4, 0.1, 0.042, 0.05)
    record = trial_factory(bs_dlfs=bs, rs_dlfs=rs)
    result = analyze_trial(record, ProgrammeOptions(interacting_models=False))
    print(f"Δ_S2HI={result.delta_s2hi:.4f} (implied 0.4286), Δ_H2SI={result.delta_h2si:.4f}, "
          f"ΔDLF%={np.round(result.delta_dlf_percent, 2)}")
    assert result.delta_s2hi == pytest.approx(1 / 0.7 - 1, rel=0.02)
    assert abs(result.delta_h2si) < 0.01
    assert result.delta_dlf_percent[2] == pytest.approx(-30.0, abs=0.5)
    assert abs(result.delta_dlf_percent[0]) < 0.5


def test_code_models_and_interacting_models_are_reported(trial_factory):
    record = trial_factory(mass_kg=90.0)
    result = analyze_trial(record, ProgrammeOptions(code_models=("iso10137", "kerr")))
    print(f"R_CM={result.r_cm}, interacting={result.r_interacting}, R_M={result.r_m:.3f}")
    assert set(result.r_cm) == {"iso10137", "kerr"}
    assert all(v > 0 for v in result.r_cm.values())
    # the calibrated MSMD adds damping through the walker: below the MF response to the same force
    assert result.r_interacting["MSMD"] < result.r_rs
    assert result.r_interacting["EMF"] < result.r_rs


def test_discrete_model_needs_insoles(trial_factory):
    with pytest.raises(TrialRecordError, match="insole"):
        analyze_trial(trial_factory(), ProgrammeOptions(force_model="discrete"))
