"""Identification of bridge properties from measured signals.

- Amplitude-dependent damping and frequency from free decay: a moving window of five response
  peaks, a least-squares exponential fit of the peak amplitudes (thesis 4.3.1, 6.4.2, Fig 4.7).
- Inertial mass ``M_I = peak(G_lc)/peak(a_mid)`` during free decay (thesis eq 5.4).
- Modal mass three ways (thesis eq 6.10–6.12).
- Steady-state shaker check: closed-form SDOF response and model error (thesis eq 6.4, 6.5).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from .errors import IdentificationError, require


@dataclass(frozen=True)
class DecayPeaks:
    """Positive peaks of a free decay, refined between samples: times (s), amplitudes (signal units)."""

    time_s: np.ndarray
    amplitude: np.ndarray


@dataclass(frozen=True)
class AmplitudeCurve:
    """A property as a polynomial in response amplitude, held constant outside the fitted range.

    ``coefficients`` highest power first (numpy.polyval order); amplitudes in m/s².
    """

    coefficients: np.ndarray
    amplitude_min: float
    amplitude_max: float

    def __call__(self, amplitude_m_s2) -> np.ndarray:
        a = np.clip(np.asarray(amplitude_m_s2, dtype=float), self.amplitude_min, self.amplitude_max)
        return np.polyval(self.coefficients, a)

    def table(self, n_points: int = 20) -> tuple[np.ndarray, np.ndarray]:
        """(amplitude m/s², value) pairs spanning the fitted range, for interpolating models."""
        a = np.linspace(self.amplitude_min, self.amplitude_max, n_points)
        return a, self(a)


@dataclass(frozen=True)
class DecayIdentification:
    """Damping ratio and natural frequency per window of peaks, and fitted curves.

    ``amplitude_m_s2`` is the mean peak amplitude of each window; ``damping_ratio`` (–) and
    ``frequency_hz`` (undamped natural frequency) belong to that amplitude.
    """

    amplitude_m_s2: np.ndarray
    damping_ratio: np.ndarray
    frequency_hz: np.ndarray
    damping_curve: AmplitudeCurve
    frequency_curve: AmplitudeCurve
    peaks: DecayPeaks

    def to_dict(self) -> dict:
        return {
            "amplitude_m_s2": self.amplitude_m_s2.tolist(),
            "damping_ratio": self.damping_ratio.tolist(),
            "frequency_hz": self.frequency_hz.tolist(),
            "damping_curve_coefficients": self.damping_curve.coefficients.tolist(),
            "frequency_curve_coefficients": self.frequency_curve.coefficients.tolist(),
            "amplitude_range_m_s2": [self.damping_curve.amplitude_min,
                                     self.damping_curve.amplitude_max],
        }


def dominant_frequency_hz(signal: np.ndarray, fs_hz: float) -> float:
    """Frequency of the largest spectral peak (Hann window, 8× zero padding)."""
    x = np.asarray(signal, dtype=float) - np.mean(signal)
    n_fft = 8 * x.size
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size), n=n_fft))
    spectrum[0] = 0.0
    return float(np.fft.rfftfreq(n_fft, 1.0 / fs_hz)[np.argmax(spectrum)])


def decay_peaks(signal: np.ndarray, fs_hz: float, min_amplitude: float = 0.0) -> DecayPeaks:
    """Positive peaks, one per cycle, each refined by a parabola through three samples.

    Refinement matters: at 500 Hz a 5.5 Hz cycle has 90 samples, and a ±1-sample error in peak
    times would bias frequencies from a five-peak window by up to 0.3 %.
    """
    x = np.asarray(signal, dtype=float)
    require(x.ndim == 1 and x.size > 16, "signal", f"shape {x.shape}",
            "pass the free-decay part as a 1-D array of several cycles")
    f_dom = dominant_frequency_hz(x, fs_hz)
    require(f_dom > 0, "signal", "has no oscillation", "pass a decaying oscillation")
    index, _ = find_peaks(x, distance=max(1, int(0.6 * fs_hz / f_dom)), height=min_amplitude)
    index = index[(index > 0) & (index < x.size - 1)]
    left, centre, right = x[index - 1], x[index], x[index + 1]
    curvature = left - 2 * centre + right
    safe = np.where(curvature < 0, curvature, -1.0)
    offset = np.where(curvature < 0, 0.5 * (left - right) / safe, 0.0)
    amplitude = centre - 0.25 * (left - right) * offset
    return DecayPeaks(time_s=(index + offset) / fs_hz, amplitude=amplitude)


def _window_fit(times: np.ndarray, amplitudes: np.ndarray) -> tuple[float, float]:
    """(damping ratio, natural frequency Hz) of one window of consecutive peaks.

    ln a_p = c − σ t fitted by least squares gives the decay rate σ = ξω_n; the damped period
    T_d from a straight-line fit of peak times against peak number; logarithmic decrement
    δ = σ T_d and ξ = δ/√(4π² + δ²); f_n = f_d/√(1 − ξ²).
    """
    number = np.arange(times.size)
    period = np.polyfit(number, times, 1)[0]
    sigma = -np.polyfit(times, np.log(amplitudes), 1)[0]
    decrement = sigma * period
    damping = decrement / np.sqrt(4 * np.pi ** 2 + decrement ** 2)
    return float(damping), float(1.0 / period / np.sqrt(1.0 - damping ** 2))


def fit_amplitude_curve(amplitude, value, degree: int = 1) -> AmplitudeCurve:
    """Least-squares polynomial of ``value`` against ``amplitude`` (thesis Fig 4.7b,c models)."""
    a = np.asarray(amplitude, dtype=float)
    v = np.asarray(value, dtype=float)
    require(a.shape == v.shape and a.ndim == 1, "amplitude/value", "shapes differ",
            "pass two 1-D arrays of equal length")
    require(a.size > degree, "amplitude", f"{a.size} points for degree {degree}",
            "use a lower degree or a longer free decay")
    return AmplitudeCurve(coefficients=np.polyfit(a, v, degree), amplitude_min=float(a.min()),
                          amplitude_max=float(a.max()))


def identify_free_decay(acceleration_m_s2: np.ndarray, fs_hz: float, window_peaks: int = 5,
                        curve_degree: int = 1,
                        noise_floor_m_s2: float = 0.0) -> DecayIdentification:
    """Damping and natural frequency against amplitude from a free decay (thesis 4.3.1, 6.4.2).

    Windows of ``window_peaks`` consecutive peaks slide one peak at a time; peaks below
    ``noise_floor_m_s2`` are ignored because their decay is dominated by noise.
    """
    require(window_peaks >= 3, "window_peaks", f"got {window_peaks}", "use at least 3 peaks")
    peaks = decay_peaks(acceleration_m_s2, fs_hz)
    keep = peaks.amplitude > max(noise_floor_m_s2, 0.0)
    # stop at the first peak under the floor: later ones are noise
    if not keep.all():
        first_bad = int(np.argmin(keep))
        keep[first_bad:] = False
    times, amps = peaks.time_s[keep], peaks.amplitude[keep]
    if times.size < window_peaks + curve_degree:
        raise IdentificationError(
            f"acceleration_m_s2: only {times.size} usable peaks in the free decay; need at least "
            f"{window_peaks + curve_degree} — pass a longer free-decay segment")
    n_windows = times.size - window_peaks + 1
    damping = np.empty(n_windows)
    frequency = np.empty(n_windows)
    amplitude = np.empty(n_windows)
    for w in range(n_windows):
        sl = slice(w, w + window_peaks)
        damping[w], frequency[w] = _window_fit(times[sl], amps[sl])
        amplitude[w] = amps[sl].mean()
    return DecayIdentification(
        amplitude_m_s2=amplitude, damping_ratio=damping, frequency_hz=frequency,
        damping_curve=fit_amplitude_curve(amplitude, damping, curve_degree),
        frequency_curve=fit_amplitude_curve(amplitude, frequency, curve_degree),
        peaks=DecayPeaks(times, amps))


@dataclass(frozen=True)
class InertialMassEstimate:
    """Inertial mass (kg) as the mean of per-cycle ratios peak(G_lc)/peak(a_mid) (thesis eq 5.4)."""

    inertial_mass_kg: float
    per_cycle_kg: np.ndarray


def identify_inertial_mass(load_cell_total_n: np.ndarray, acceleration_m_s2: np.ndarray,
                           fs_hz: float) -> InertialMassEstimate:
    """M_I from the free-decay part, when only the bridge's inertial force loads the cells.

    The static part of the load-cell sum (bridge self-weight, tare) is removed by its mean; each
    acceleration peak is paired with the load-cell peak nearest in time.
    """
    g = np.asarray(load_cell_total_n, dtype=float)
    a = np.asarray(acceleration_m_s2, dtype=float)
    require(g.shape == a.shape and g.ndim == 1, "load_cell_total_n",
            f"shape {g.shape} vs acceleration {a.shape}", "pass the same free-decay samples")
    g = g - g.mean()
    a = a - a.mean()
    acc_peaks = decay_peaks(a, fs_hz)
    force_peaks = decay_peaks(g, fs_hz)
    if acc_peaks.time_s.size == 0 or force_peaks.time_s.size == 0:
        raise IdentificationError("free decay has no peaks; pass a segment with oscillation")
    nearest = np.abs(force_peaks.time_s[None, :] - acc_peaks.time_s[:, None]).argmin(axis=1)
    ratio = force_peaks.amplitude[nearest] / acc_peaks.amplitude
    return InertialMassEstimate(inertial_mass_kg=float(ratio.mean()), per_cycle_kg=ratio)


def inertial_force_n(acceleration_m_s2, inertial_mass_kg: float) -> np.ndarray:
    """G_I = M_I · a_mid (thesis eq 5.3–5.4)."""
    return inertial_mass_kg * np.asarray(acceleration_m_s2, dtype=float)


@dataclass(frozen=True)
class ModalMassEstimates:
    """The three mutually-confirming modal masses of thesis 6.4.2 (kg)."""

    from_mass_distribution_kg: float
    from_inertial_mass_kg: float
    from_frequency_shift_kg: float
    mass_per_length_from_inertial_kg_m: float

    @property
    def spread_kg(self) -> float:
        values = (self.from_mass_distribution_kg, self.from_inertial_mass_kg,
                  self.from_frequency_shift_kg)
        return max(values) - min(values)


def modal_mass_uniform(mass_per_length_kg_m: float, span_m: float, lumped_mass_kg: float = 0.0,
                       lumped_shape_value: float = 1.0) -> float:
    """M_b = ∫ m φ² dx + M_fp φ(x_fp)² = m L/2 + M_fp φ² for φ = sin(πx/L) (thesis eq 6.10)."""
    require(mass_per_length_kg_m > 0, "mass_per_length_kg_m", f"got {mass_per_length_kg_m}",
            "use kg/m > 0")
    require(span_m > 0, "span_m", f"got {span_m}", "use metres > 0")
    return mass_per_length_kg_m * span_m / 2.0 + lumped_mass_kg * lumped_shape_value ** 2


def mass_per_length_from_inertial(inertial_mass_kg: float, span_m: float,
                                  lumped_mass_kg: float = 0.0,
                                  lumped_shape_value: float = 1.0) -> float:
    """m from M_I = ∫ m φ dx + M_fp φ(x_fp) = 2 m L/π + M_fp φ (thesis eq 6.11)."""
    m = (inertial_mass_kg - lumped_mass_kg * lumped_shape_value) * np.pi / (2.0 * span_m)
    require(m > 0, "inertial_mass_kg", f"{inertial_mass_kg} kg is below the lumped mass",
            "check the inertial mass and the force-plate mass")
    return float(m)


def modal_mass_from_frequency_shift(reference_modal_mass_kg: float, reference_frequency_hz: float,
                                    frequency_hz: float) -> float:
    """M_b = M_ub f_ub²/f_b² for added mass without added stiffness (thesis eq 6.12)."""
    require(frequency_hz > 0, "frequency_hz", f"got {frequency_hz}", "use Hz > 0")
    return reference_modal_mass_kg * (reference_frequency_hz / frequency_hz) ** 2


def modal_mass_three_ways(mass_per_length_kg_m: float, span_m: float, lumped_mass_kg: float,
                          inertial_mass_kg: float, reference_modal_mass_kg: float,
                          reference_frequency_hz: float, frequency_hz: float) -> ModalMassEstimates:
    """Modal mass from the mass distribution, the inertial mass and the frequency shift.

    The lumped mass (force plate) sits at mid-span, where φ = 1 (thesis 6.4.2).
    """
    m_inertial = mass_per_length_from_inertial(inertial_mass_kg, span_m, lumped_mass_kg)
    return ModalMassEstimates(
        from_mass_distribution_kg=modal_mass_uniform(mass_per_length_kg_m, span_m, lumped_mass_kg),
        from_inertial_mass_kg=modal_mass_uniform(m_inertial, span_m, lumped_mass_kg),
        from_frequency_shift_kg=modal_mass_from_frequency_shift(
            reference_modal_mass_kg, reference_frequency_hz, frequency_hz),
        mass_per_length_from_inertial_kg_m=m_inertial)


def steady_state_acceleration(force_amplitude_n: float, modal_mass_kg: float,
                              frequency_ratio, damping_ratio: float) -> np.ndarray:
    """Steady-state acceleration amplitude of a modal SDOF under G_0 sin(ωt) (thesis eq 6.4).

    a = G_0 β² / (M √((1 − β²)² + (2ξβ)²)), β = ω/ω_bs.
    """
    beta = np.asarray(frequency_ratio, dtype=float)
    require(modal_mass_kg > 0, "modal_mass_kg", f"got {modal_mass_kg}", "use kg > 0")
    return force_amplitude_n * beta ** 2 / (
        modal_mass_kg * np.sqrt((1 - beta ** 2) ** 2 + (2 * damping_ratio * beta) ** 2))


def model_error_percent(estimated, measured) -> np.ndarray:
    """ε_NM = 100 (a_e − a_m)/a_m (thesis eq 6.5)."""
    measured = np.asarray(measured, dtype=float)
    require(bool(np.all(measured != 0)), "measured", "contains zeros", "drop zero amplitudes")
    return 100.0 * (np.asarray(estimated, dtype=float) - measured) / measured


def sine_amplitude(signal: np.ndarray, fs_hz: float, frequency_hz: float) -> float:
    """Amplitude of the ``frequency_hz`` component by least squares on sin/cos/offset.

    Used to read the measured steady-state response of a shaker test at the known excitation
    frequency; noise at other frequencies does not bias it.
    """
    x = np.asarray(signal, dtype=float)
    t = np.arange(x.size) / fs_hz
    basis = np.column_stack([np.sin(2 * np.pi * frequency_hz * t),
                             np.cos(2 * np.pi * frequency_hz * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    return float(np.hypot(coef[0], coef[1]))
