"""Identification checked against closed forms and independently integrated ODEs."""
import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from hsi_analysis.errors import IdentificationError
from hsi_analysis.identification import (identify_free_decay, identify_inertial_mass,
                                         modal_mass_three_ways, modal_mass_uniform,
                                         model_error_percent, sine_amplitude,
                                         steady_state_acceleration)

FS = 500.0


def test_constant_damping_from_exponential_decay_closed_form():
    """a(t) = A e^{−ξω t} cos(ω_d t): the identifier must return ξ and f_n in every window."""
    xi, f_n = 0.006, 5.55
    omega = 2 * np.pi * f_n
    t = np.arange(int(20 * FS)) / FS
    a = 1.2 * np.exp(-xi * omega * t) * np.cos(omega * np.sqrt(1 - xi ** 2) * t)
    result = identify_free_decay(a, FS)
    err_xi = np.abs(result.damping_ratio / xi - 1).max()
    err_f = np.abs(result.frequency_hz / f_n - 1).max()
    print(f"constant decay: max damping error {err_xi:.2e}, max frequency error {err_f:.2e}")
    assert err_xi < 0.005 and err_f < 1e-4


def amplitude_dependent_decay(xi_of_a, f_of_a, a0, duration_s):
    """Free vibration of ÿ + 2ξ(A)ω(A)ẏ + ω(A)²y = 0, A the acceleration amplitude
    ω²√(y² + (ẏ/ω)²), integrated by DOP853; returns the acceleration ÿ sampled at FS."""

    def rhs(_t, state):
        y, v = state
        omega = 2 * np.pi * f_of_a(1.0)  # first guess, refined below
        for _ in range(3):  # A depends on ω, which depends on A: a short fixed point
            amp = omega ** 2 * np.hypot(y, v / omega)
            omega = 2 * np.pi * f_of_a(amp)
        return [v, -2 * xi_of_a(amp) * omega * v - omega ** 2 * y]

    omega0 = 2 * np.pi * f_of_a(a0)
    t = np.arange(int(duration_s * FS)) / FS
    sol = solve_ivp(rhs, (0, t[-1]), [a0 / omega0 ** 2, 0.0], t_eval=t, method="DOP853",
                    rtol=1e-10, atol=1e-14)
    return np.array([rhs(0, s)[1] for s in sol.y.T])


def test_amplitude_dependent_damping_and_frequency_recovered():
    """Warwick-like: damping rising and frequency falling with amplitude (thesis Fig 4.7)."""
    xi_of_a = lambda a: 0.002 + 0.002 * a          # noqa: E731
    f_of_a = lambda a: 2.45 - 0.03 * a              # noqa: E731
    acc = amplitude_dependent_decay(xi_of_a, f_of_a, a0=1.5, duration_s=45.0)
    result = identify_free_decay(acc, FS, noise_floor_m_s2=0.05)
    a = result.amplitude_m_s2
    err_xi = np.abs(result.damping_ratio / xi_of_a(a) - 1)
    err_f = np.abs(result.frequency_hz / f_of_a(a) - 1)
    print(f"amplitude range {a.min():.2f}-{a.max():.2f} m/s², {a.size} windows: "
          f"max damping error {err_xi.max():.2%}, max frequency error {err_f.max():.3%}")
    print(f"fitted damping curve {result.damping_curve.coefficients}, "
          f"frequency curve {result.frequency_curve.coefficients}")
    assert a.max() > 1.0 and a.min() < 0.5
    assert err_xi.max() < 0.03
    assert err_f.max() < 5e-4
    assert result.damping_curve.coefficients == pytest.approx([0.002, 0.002], rel=0.05)
    assert result.frequency_curve.coefficients == pytest.approx([-0.03, 2.45], rel=0.02)
    # the curve is held constant outside the identified amplitude range
    assert result.damping_curve(10.0) == pytest.approx(result.damping_curve(a.max()))


def test_too_short_decay_raises():
    t = np.arange(200) / FS
    with pytest.raises(IdentificationError, match="free-decay"):
        identify_free_decay(np.exp(-t) * np.cos(2 * np.pi * 5.5 * t), FS)


def test_inertial_mass_from_free_decay():
    rng = np.random.default_rng(1)
    t = np.arange(int(6 * FS)) / FS
    acc = 0.8 * np.exp(-0.2 * t) * np.cos(2 * np.pi * 5.55 * t)
    g_lc = 9200.0 + 610.0 * acc + rng.normal(0, 2.0, t.size)
    est = identify_inertial_mass(g_lc, acc, FS)
    print(f"inertial mass {est.inertial_mass_kg:.1f} kg from {est.per_cycle_kg.size} cycles")
    assert est.inertial_mass_kg == pytest.approx(610.0, rel=0.01)


def test_modal_mass_three_ways_against_thesis_figures_and_quadrature():
    """Thesis 6.4.2: 100.1 kg/m over 9 m with a 38 kg plate, M_I = 610 kg, M_ub = 417 kg at
    6 Hz, covered 5.55 Hz — three estimates near 487 kg."""
    est = modal_mass_three_ways(100.1, 9.0, 38.0, 610.0, 417.0, 6.0, 5.55)
    print(f"modal masses {est.from_mass_distribution_kg:.1f}, {est.from_inertial_mass_kg:.1f}, "
          f"{est.from_frequency_shift_kg:.1f} kg; m from M_I "
          f"{est.mass_per_length_from_inertial_kg_m:.1f} kg/m")
    assert est.mass_per_length_from_inertial_kg_m == pytest.approx(99.8, abs=0.1)
    for value in (est.from_mass_distribution_kg, est.from_inertial_mass_kg,
                  est.from_frequency_shift_kg):
        assert value == pytest.approx(487.0, abs=2.5)
    assert est.spread_kg < 3.0
    integral, _ = quad(lambda x: 100.1 * np.sin(np.pi * x / 9.0) ** 2, 0.0, 9.0)
    assert modal_mass_uniform(100.1, 9.0, 38.0) == pytest.approx(integral + 38.0, rel=1e-10)


@pytest.mark.parametrize("beta", [0.9, 0.97, 1.0, 1.04, 1.2])
def test_steady_state_closed_form_against_integrated_sdof(beta):
    """Eq 6.4 against the steady state of q̈ + 2ξωq̇ + ω²q = G_0 sin(βωt)/M integrated by DOP853."""
    f_bs, xi, mass, g0 = 5.6, 0.02, 526.0, 50.0
    omega = 2 * np.pi * f_bs
    t = np.arange(int(12 * FS)) / FS

    def rhs(tt, s):
        return [s[1], g0 * np.sin(beta * omega * tt) / mass - 2 * xi * omega * s[1]
                - omega ** 2 * s[0]]

    sol = solve_ivp(rhs, (0, t[-1]), [0.0, 0.0], t_eval=t, method="DOP853", rtol=1e-10,
                    atol=1e-13)
    acc = np.array([rhs(tt, s)[1] for tt, s in zip(t, sol.y.T)])
    steady = acc[t > 9.0]
    measured = sine_amplitude(steady, FS, beta * f_bs)
    estimated = float(steady_state_acceleration(g0, mass, beta, xi))
    err = float(model_error_percent(estimated, measured))
    print(f"beta={beta}: eq 6.4 {estimated:.4f} m/s², integrated {measured:.4f}, ε_NM {err:.3f} %")
    assert abs(err) < 0.1
