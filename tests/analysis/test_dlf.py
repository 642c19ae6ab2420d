"""DLF extraction against synthetic forces whose Fourier coefficients are known in closed form."""
import numpy as np
import pytest

from hsi_analysis.dlf import (delta_dlf_percent, dlf_spectrum, relative_change_percent,
                              single_step_harmonics)
from hsi_analysis.errors import AnalysisInputError

G = 9.81
DLFS = np.array([0.40, 0.10, 0.06, 0.05, 0.04])
PHASES = np.array([0.0, -1.2, 0.7, 2.0, -2.5])


def fourier_force(phase_cycles, weight_n):
    """W_p [1 + Σ DLF_k cos(2π k θ + φ_k)] for a phase θ counted in steps (thesis eq 4.1)."""
    k = np.arange(1, DLFS.size + 1)[:, None]
    return weight_n * (1.0 + (DLFS[:, None] * np.cos(2 * np.pi * k * phase_cycles
                                                     + PHASES[:, None])).sum(axis=0))


@pytest.mark.parametrize("pacing_hz,duration_s", [(1.87, 20.37), (2.4, 13.3), (1.6, 31.1)])
def test_dlfs_of_periodic_force_non_integer_cycles(pacing_hz, duration_s):
    fs, weight = 500.0, 75.0 * G
    t = np.arange(int(duration_s * fs)) / fs
    force = fourier_force(pacing_hz * t, weight)
    result = dlf_spectrum(force, fs, pacing_hz, weight, n_harmonics=5)
    rel = np.abs(result.dlf / DLFS - 1.0)
    print(f"f_w={pacing_hz} Hz, {duration_s} s: max relative DLF error {rel.max():.2e}")
    assert rel.max() < 0.01
    assert result.n_steps % 2 == 0
    # phase referred to the first kept sample
    t0 = result.trim_start_index / fs
    expected = np.angle(np.exp(1j * (2 * np.pi * np.arange(1, 6) * pacing_hz * t0 + PHASES)))
    phase_err = np.abs(np.angle(np.exp(1j * (result.phase_rad - expected))))
    print(f"  max phase error {phase_err.max():.2e} rad")
    assert phase_err.max() < 0.01


def test_dlfs_with_step_timing_jitter():
    """Non-accumulating step-time jitter of σ = 1 ms: the periodic part of the force keeps
    its Fourier amplitude times the jitter's characteristic function exp(-(2πk f_w σ)²/2),
    here > 0.998 for k ≤ 5, so the DLFs must stay within 1 %."""
    rng = np.random.default_rng(7)
    fs, pacing, weight, sigma = 500.0, 1.87, 82.0 * G, 0.001
    n_steps = 40
    step_times = np.arange(n_steps + 1) / pacing + rng.normal(0.0, sigma, n_steps + 1)
    t = np.arange(int(step_times[-1] * fs)) / fs
    t = t[t >= step_times[0]]
    phase = np.interp(t, step_times, np.arange(n_steps + 1))  # one step per unit of phase
    force = fourier_force(phase, weight)
    result = dlf_spectrum(force, fs, pacing, weight)
    rel = np.abs(result.dlf / DLFS - 1.0)
    print(f"jittered pacing: relative DLF errors {np.round(rel, 4)}")
    assert rel.max() < 0.01


def test_single_step_half_sine_against_fourier_series():
    """A half-sine step P sin(πt/T) repeated back to back is |sin|, whose Fourier series is
    A_0 = 2P/π, A_n = 4P/(π(4n²−1)) at n/T; this is the pulse's Fourier transform sampled
    at n/T and scaled by 2/T."""
    fs, t_s, peak, weight = 500.0, 0.62, 900.0, 70 * G
    t = np.arange(int(round(t_s * fs))) / fs
    step = peak * np.sin(np.pi * t / t_s)
    result = single_step_harmonics(step, fs, weight, n_harmonics=4)
    n = np.arange(1, 5)
    expected = np.concatenate([[2 * peak / np.pi], 4 * peak / (np.pi * (4 * n**2 - 1))]) / weight
    rel = np.abs(result.amplitude / expected - 1.0)
    print(f"half-sine step harmonics A0..A4 relative error {np.round(rel, 5)}")
    assert result.step_frequency_hz == pytest.approx(1 / t_s, rel=1e-3)
    assert rel.max() < 0.01


def test_delta_dlf_percent_and_errors():
    assert delta_dlf_percent([0.09, 0.4], [0.1, 0.4]) == pytest.approx([-10.0, 0.0])
    assert relative_change_percent(1.1, 1.0) == pytest.approx(10.0)
    with pytest.raises(AnalysisInputError, match="reference"):
        delta_dlf_percent([0.1], [0.0])
    with pytest.raises(AnalysisInputError, match="pacing_hz"):
        dlf_spectrum(np.ones(1000), 500.0, 0.0, 700.0)
    with pytest.raises(AnalysisInputError, match="two whole steps"):
        dlf_spectrum(np.ones(100), 500.0, 2.0, 700.0)
