"""Thesis 2.5 single-pedestrian example: modal vs FE, convergence with dt, reported figures."""
import numpy as np
import pytest

from hsi_model.metrics import max_running_rms
from hsi_model.property_tracking import track_bridge_mode

from helpers import SPAN_M, WALKER, crossing, fe_example, make_model, modal_example, run

FS = 100.0


@pytest.fixture(scope="module")
def rms():
    _, g, x = crossing(FS)
    out = {}
    for kind in ("MF", "MM", "MSMD"):
        for name, bridge in (("MA", modal_example()), ("FE", fe_example())):
            r = run(kind, bridge, FS, g, x)
            out[kind, name] = max_running_rms(r.acceleration_m_s2[:, 0], FS)
    return out


def test_walker_coefficients_match_thesis():
    # Thesis 2.5.3: c_p = 612.5 N·s/m and k_p = 14.11 kN/m for 73.85 kg, 2.2 Hz, ξ_p = 0.3.
    assert WALKER.damping_n_s_m == pytest.approx(612.5, abs=0.05)
    assert WALKER.stiffness_n_m == pytest.approx(14110, rel=5e-4)


@pytest.mark.parametrize("kind", ["MF", "MM", "MSMD"])
def test_modal_and_fe_agree_within_one_percent(rms, kind):
    ma, fe = rms[kind, "MA"], rms[kind, "FE"]
    print(f"{kind}: max 1-s RMS MA={ma:.4f} FE={fe:.4f} m/s², diff={(fe - ma) / ma:+.2%}")
    assert abs(fe - ma) / ma < 0.01


def test_model_ordering_reported_in_thesis(rms):
    # Thesis 2.5.3: MM slightly below MF; SMD about 30 % below MF.
    mf, mm, smd = rms["MF", "MA"], rms["MM", "MA"], rms["MSMD", "MA"]
    print(f"MM/MF={mm / mf:.3f}  SMD/MF={smd / mf:.3f}")
    assert 0.95 < mm / mf < 1.0
    assert 0.62 < smd / mf < 0.78


@pytest.mark.parametrize("kind", ["MF", "MSMD"])
@pytest.mark.parametrize("method", ["exact", "newmark"])
def test_converges_with_time_step(kind, method):
    # Newmark's period elongation detunes the resonant build-up, so it needs finer steps.
    rates = (25.0, 50.0, 100.0, 200.0) if method == "exact" else (100.0, 200.0, 400.0, 800.0)
    values = []
    for fs in rates:
        _, g, x = crossing(fs)
        values.append(max_running_rms(run(kind, modal_example(4), fs, g, x, method=method)
                                      .acceleration_m_s2[:, 0], fs))
    diffs = np.abs(np.diff(values))
    print(f"{kind} {method}: 1-s RMS at fs {rates} Hz = {np.round(values, 5)}, successive diffs {diffs}")
    assert np.all(np.diff(diffs) < 0) and diffs[-1] / values[-1] < 2e-3


def test_exact_and_newmark_agree_at_fine_step():
    _, g, x = crossing(200.0)
    a = run("MSMD", modal_example(4), 200.0, g, x, method="exact").acceleration_m_s2[:, 0]
    _, g, x = crossing(800.0)
    b = run("MSMD", modal_example(4), 800.0, g, x, method="newmark").acceleration_m_s2[:, 0]
    ra, rb = max_running_rms(a, 200.0), max_running_rms(b, 800.0)
    print(f"MSMD exact {ra:.5f} vs Newmark {rb:.5f}")
    assert abs(ra - rb) / ra < 2e-3


def test_tracked_bridge_mode_under_walker_matches_fig_2_10():
    # Thesis 2.5.3 / Fig 2.10 (FE): frequency lowest and damping highest at mid-span;
    # divergences ≈ 0.009 Hz (SMD) and ≈ 0.4 % damping (SMD), ≈ 0.006 Hz (MM).
    x = np.linspace(0.0, SPAN_M, 51)
    fe = fe_example()
    out = {}
    for kind in ("MM", "MSMD"):
        opts = {"coriolis": False} if kind == "MM" else {}
        model = make_model(kind, fe, [SPAN_M / 2], 100.0, [WALKER], **opts)
        out[kind] = track_bridge_mode(model, x[:, None])
    f_mm, _ = out["MM"]
    f_smd, xi_smd = out["MSMD"]
    print(f"MM Δf={f_mm[0] - f_mm.min():.4f} Hz; SMD Δf={f_smd[0] - f_smd.min():.4f} Hz, "
          f"Δξ={100 * (xi_smd.max() - xi_smd[0]):.3f} %")
    assert np.argmin(f_smd) == 25 and np.argmax(xi_smd) == 25 and np.argmin(f_mm) == 25
    assert f_mm[0] - f_mm.min() == pytest.approx(0.006, abs=0.002)
    assert f_smd[0] - f_smd.min() == pytest.approx(0.009, abs=0.003)
    assert 100 * (xi_smd.max() - xi_smd[0]) == pytest.approx(0.4, abs=0.1)
