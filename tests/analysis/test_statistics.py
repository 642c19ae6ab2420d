"""Hypothesis tests against scipy.stats; KDE error model against its defining moments."""
import numpy as np
import pytest
from scipy import stats

from hsi_analysis.errors import AnalysisInputError
from hsi_analysis.statistics import (KdeErrorModel, density_mode, f_test_variances,
                                     probability_not_positive, relative_error,
                                     t_test_equal_variances)


@pytest.mark.parametrize("seed,n_a,n_b,shift,scale", [(1, 5, 5, 0.3, 1.0), (2, 15, 12, 0.0, 2.0),
                                                     (3, 5, 15, 1.5, 0.5), (4, 30, 30, 0.05, 1.1)])
def test_t_test_matches_scipy(seed, n_a, n_b, shift, scale):
    rng = np.random.default_rng(seed)
    a = rng.normal(1.0 + shift, 0.2, n_a)
    b = rng.normal(1.0, 0.2 * scale, n_b)
    ours = t_test_equal_variances(a, b)
    ref = stats.ttest_ind(a, b, equal_var=True)
    print(f"t={ours.statistic:.4f} p={ours.p_value:.6f} scipy p={ref.pvalue:.6f}")
    assert ours.statistic == pytest.approx(ref.statistic, rel=1e-10)
    assert ours.p_value == pytest.approx(ref.pvalue, rel=1e-8, abs=1e-14)


@pytest.mark.parametrize("seed,n_a,n_b,scale", [(5, 5, 5, 1.0), (6, 15, 15, 3.0), (7, 8, 20, 0.4)])
def test_f_test_matches_scipy_f_distribution(seed, n_a, n_b, scale):
    rng = np.random.default_rng(seed)
    a = rng.normal(0.0, scale, n_a)
    b = rng.normal(0.0, 1.0, n_b)
    ours = f_test_variances(a, b)
    f = np.var(a, ddof=1) / np.var(b, ddof=1)
    dist = stats.f(n_a - 1, n_b - 1)
    p_ref = 2 * min(dist.cdf(f), dist.sf(f))
    print(f"F={ours.statistic:.4f} p={ours.p_value:.6f} scipy.stats.f p={p_ref:.6f}")
    assert ours.statistic == pytest.approx(f, rel=1e-12)
    assert ours.p_value == pytest.approx(min(1.0, p_ref), rel=1e-8)


def test_f_test_is_symmetric_in_its_two_tails():
    rng = np.random.default_rng(8)
    a, b = rng.normal(0, 1, 9), rng.normal(0, 2, 11)
    assert f_test_variances(a, b).p_value == pytest.approx(f_test_variances(b, a).p_value,
                                                           rel=1e-10)


def test_kde_draws_reproduce_sample_mean_and_variance():
    """A Gaussian KDE has the sample mean and variance var + h²."""
    rng = np.random.default_rng(9)
    observed = rng.gamma(2.0, 0.05, 400) - 0.1      # skewed, like an insole error
    model = KdeErrorModel.from_samples("insole", observed)
    draws = model.draw(np.random.default_rng(10), 200_000)
    var_expected = observed.var() + model.bandwidth ** 2
    print(f"KDE draws mean {draws.mean():.5f} vs {observed.mean():.5f}; "
          f"var {draws.var():.6f} vs {var_expected:.6f}")
    assert draws.mean() == pytest.approx(observed.mean(), abs=4 * np.sqrt(var_expected / 2e5))
    assert draws.var() == pytest.approx(var_expected, rel=0.02)
    grid = np.linspace(-0.5, 0.8, 2001)
    assert np.trapezoid(model.density(grid), grid) == pytest.approx(1.0, abs=1e-3)
    # seeded: the same seed gives the same draws
    assert np.array_equal(model.draw(np.random.default_rng(3), 5),
                          model.draw(np.random.default_rng(3), 5))


def test_mode_and_probability_helpers():
    rng = np.random.default_rng(11)
    values = rng.normal(0.2, 0.1, 10_000)
    assert density_mode(values) == pytest.approx(0.2, abs=0.02)
    assert probability_not_positive(values) == pytest.approx(stats.norm.cdf(-2.0), abs=0.01)
    assert relative_error(2.0, 1.5) == pytest.approx(0.25)


def test_bad_input_raises_named_errors():
    with pytest.raises(AnalysisInputError, match="a: 1 values"):
        t_test_equal_variances([1.0], [1.0, 2.0])
    with pytest.raises(AnalysisInputError, match="constant"):
        f_test_variances([1.0, 2.0], [3.0, 3.0])
    with pytest.raises(AnalysisInputError, match="NaN"):
        t_test_equal_variances([1.0, np.nan], [1.0, 2.0])
