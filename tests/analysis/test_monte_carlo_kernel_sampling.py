"""The Monte Carlo kernel's own pieces against independent formulations: the in-kernel KDE
sampler against the KDE's distribution function, the tabulated step coefficients against
the exact update at every peak, and the four-section filter cascade (padded with identity
sections) against scipy's ``sosfiltfilt`` for filters of 1 to 6 sections."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter, sosfilt_zi, sosfiltfilt
from scipy.special import ndtr
from scipy.stats import kstest

from hsi_analysis import monte_carlo_kernel as kernel
from hsi_analysis.monte_carlo import normal_quantile_table, simulate_peaks
from hsi_analysis.statistics import KdeErrorModel


def _kde_cdf(model: KdeErrorModel):
    s, h = model.samples, model.bandwidth
    return lambda x: ndtr((np.asarray(x)[..., None] - s) / h).mean(axis=-1)


@pytest.mark.parametrize("shape", ["skewed", "bimodal"])
def test_in_kernel_draws_follow_the_kde(shape):
    """2·10^5 draws of 64 streams: Kolmogorov–Smirnov against the KDE's own CDF (a mixture
    of normal CDFs, evaluated directly), and the KDE's mean and variance (mean of the
    samples; their variance plus h²)."""
    rng = np.random.default_rng(3)
    raw = rng.gamma(2.0, 0.05, 400) - 0.1 if shape == "skewed" else \
        np.r_[rng.normal(-0.1, 0.02, 300), rng.normal(0.15, 0.04, 200)]
    model = KdeErrorModel.from_samples("insole", raw)
    states = rng.integers(0, 2 ** 64, size=64, dtype=np.uint64, endpoint=False)
    draws = kernel.draw_many(states, model.samples, model.bandwidth, normal_quantile_table(),
                             3200).ravel()
    result = kstest(draws, _kde_cdf(model))
    assert result.pvalue > 1e-3, result
    assert abs(draws.mean() - model.samples.mean()) < 4 * draws.std() / np.sqrt(draws.size)
    expected_var = model.samples.var() + model.bandwidth ** 2
    assert abs(draws.var() / expected_var - 1) < 0.01


def test_in_kernel_streams_are_seeded_and_independent():
    """The same states give the same draws; different lanes are uncorrelated; a zero
    bandwidth draws only the observed errors (the empirical distribution)."""
    model = KdeErrorModel.from_samples("insole", np.linspace(-0.2, 0.2, 41))
    table = normal_quantile_table()
    seeds = np.random.default_rng(1).integers(0, 2 ** 64, 8, dtype=np.uint64, endpoint=False)
    a = kernel.draw_many(seeds.copy(), model.samples, model.bandwidth, table, 5000)
    b = kernel.draw_many(seeds.copy(), model.samples, model.bandwidth, table, 5000)
    np.testing.assert_array_equal(a, b)
    corr = np.corrcoef(a.T)[np.triu_indices(8, 1)]
    assert np.max(np.abs(corr)) < 0.06
    exact = kernel.draw_many(seeds.copy(), model.samples, 0.0, table, 2000)
    assert set(np.round(exact.ravel(), 12)) <= set(np.round(model.samples, 12))
    counts = np.unique(exact, return_counts=True)[1]
    assert counts.size == 41 and counts.min() > 0.6 * exact.size / 41


def test_two_pass_draws_are_the_one_draw_function_bit_for_bit():
    """The kernel's draws (generator and index arithmetic in one pass, table reads in a
    second) equal splitmix64 then kde_draw, one draw at a time, to the last bit."""
    model = KdeErrorModel.from_samples("insole", np.random.default_rng(3).normal(0, 0.08, 500))
    table = normal_quantile_table()
    seeds = np.random.default_rng(2).integers(0, 2 ** 64, 5, dtype=np.uint64, endpoint=False)
    ours = kernel.draw_many(seeds.copy(), model.samples, model.bandwidth, table, 300)
    ref = np.empty_like(ours)
    for j, state in enumerate(seeds):
        for k in range(ours.shape[0]):
            state, bits = kernel.splitmix64(np.uint64(state))
            ref[k, j] = kernel.kde_draw(np.uint64(bits), model.samples, model.bandwidth, table)
    # draw_many returns the kernel's force factor 1 + ε minus 1
    np.testing.assert_array_equal(ours, (1.0 + ref) - 1.0)


def _amplitude_case():
    from hsi_model.amplitude_dependent import AmplitudeDependence
    fs, f_b = 250.0, 5.57
    t = np.arange(int(20 * fs)) / fs
    u = np.where(t < 14, 300 * np.sin(np.pi * t / 14) * np.cos(2 * np.pi * f_b * t), 0.0)
    a = np.linspace(0.02, 0.6, 32)
    table = AmplitudeDependence(a, 0.004 + 0.01 * a, 5.60 - 0.08 * a)
    rng = np.random.default_rng(7)
    n = 40
    return dict(u=u, fs=fs, table=table, f_scale=1 / (1 - rng.normal(0, 0.004, n)),
                xi_scale=1 / (1 - rng.normal(0, 0.1, n)),
                force_scale=1 + rng.normal(0, 0.08, (u.size, n)))


def test_tabulated_coefficients_converge_to_the_exact_update():
    """With the insole noise (many peaks of |a|) and without, reading the step
    coefficients off the per-realisation table converges to recomputing them exactly at
    every peak as 1/refine² (linear interpolation of smooth coefficients), and at the
    default (4 points per cell of the ξ(a), f(a) table) no peak moves by 1e-7 (relative)."""
    from hsi_analysis.metrics import filter_for_bridge
    c = _amplitude_case()
    spec = filter_for_bridge("monash")
    for scale in (c["force_scale"], None):
        common = dict(dependence=c["table"], peak_shape=1.0, filter=spec,
                      n_window=int(0.8 * c["u"].size), force_scale=scale)
        args = (c["u"], 5.57, 0.006, 2.5e4, 0.9, c["fs"], c["f_scale"], c["xi_scale"])
        exact = simulate_peaks(*args, **common, coefficient_refine=0)
        error = {r: np.max(np.abs(simulate_peaks(*args, **common, coefficient_refine=r)
                                  / exact - 1)) for r in (1, 4, 16)}
        assert error[4] < error[1] / 10 and error[16] < error[4] / 10, error
        assert error[4] < 1e-7, error
        np.testing.assert_allclose(simulate_peaks(*args, **common), exact, rtol=1e-7)
        assert np.ptp(exact) / exact.mean() > 0.05     # the realisations differ


@pytest.mark.parametrize("order,kind", [(1, "lowpass"), (2, "bandpass"), (3, "bandpass"),
                                        (4, "bandpass"), (6, "lowpass")])
@pytest.mark.parametrize("n_t,padlen", [(3000, 600), (2997, 601)])
def test_filter_cascade_equals_sosfiltfilt(order, kind, n_t, padlen):
    """kernel.filtered_peaks (sections in groups of four, identity-padded; four samples
    per pass and the rest one by one) against scipy.signal.sosfiltfilt with the same even
    padding, for 1–6 sections; the second length leaves 3 samples of the forward pass and
    2 of the backward pass to the one-by-one path."""
    fs = 200.0
    sos = butter(order, [4.0, 7.0] if kind == "bandpass" else 8.0, btype=kind, fs=fs,
                 output="sos")
    rng = np.random.default_rng(order)
    history = np.ascontiguousarray(np.cumsum(rng.normal(size=(n_t, 13)), axis=0) * 1e-3
                                   + np.sin(np.arange(n_t) / fs * 2 * np.pi * 5.5)[:, None])
    window = 2400
    padded, zi = kernel.padded_sections(sos, sosfilt_zi(sos))
    assert padded.shape[0] % 4 == 0
    ours = np.empty(13)
    kernel.filtered_peaks(history, window, padded, zi, padlen, ours,
                          np.empty((history.shape[0] + 2 * padlen, 13)))
    ref = np.max(np.abs(sosfiltfilt(sos, history, axis=0, padtype="even",
                                    padlen=padlen)[:window]), axis=0)
    np.testing.assert_allclose(ours, ref, rtol=1e-11)
    # windows ending anywhere in a block of four samples read the same as scipy
    filtered = np.abs(sosfiltfilt(sos, history, axis=0, padtype="even", padlen=padlen))
    for n_window in (window - 1, window + 1, window + 2):
        kernel.filtered_peaks(history, n_window, padded, zi, padlen, ours,
                              np.empty((n_t + 2 * padlen, 13)))
        np.testing.assert_allclose(ours, np.max(filtered[:n_window], axis=0), rtol=1e-11)


def test_even_grid_lookup_equals_the_cell_search():
    """The coefficient lookup on an evenly spaced grid (cell and fraction from one
    multiplication) reads the same coefficients as the cell search with divisions, inside
    the grid and beyond both ends (held), and an uneven grid is not taken for an even one."""
    rng = np.random.default_rng(7)
    table_a = np.linspace(0.05, 1.9, 64)
    grid, coefs = kernel.coefficient_table(
        1.0 + rng.normal(0, 0.01, 3), 1.0 + rng.normal(0, 0.1, 3), table_a,
        0.004 + 0.01 * table_a, 5.6 - 0.08 * table_a, 4, 1 / 2.5e4, 1 / 500)
    inv_step = kernel.inverse_spacing(grid)
    np.testing.assert_allclose(inv_step, (grid.size - 1) / (grid[-1] - grid[0]), rtol=1e-12)
    amplitudes = np.concatenate([rng.uniform(0.0, 2.5, 2000), grid[:5], grid[-3:],
                                 [0.0, 0.05, 1.9, 10.0]])
    even, searched = np.empty((10, 3)), np.empty((10, 3))
    for a in amplitudes:
        for j in range(3):
            kernel.set_from_table(even, j, a, grid, coefs, inv_step)
            kernel.set_from_table(searched, j, a, grid, coefs, 0.0)
        np.testing.assert_allclose(even, searched, rtol=1e-12, atol=0)
    # beyond the ends the end rows are held
    kernel.set_from_table(even, 0, -1.0, grid, coefs, inv_step)
    np.testing.assert_array_equal(even[:, 0], coefs[0, 0])
    uneven = grid.copy()
    uneven[10] += 1e-4 * (grid[1] - grid[0])
    assert kernel.inverse_spacing(uneven) == 0.0
    assert kernel.inverse_spacing(grid[::-1]) == 0.0
    assert kernel.inverse_spacing(np.array([1.0])) == 0.0
